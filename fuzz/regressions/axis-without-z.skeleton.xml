<skeleton blendmode="average">
    <bones>
        <bone id="0" name="zzwxy">
            <position x="0" y="0" z="0" />
            <rotation angle="0">
                <axis x="1" y="0" z="0" />
            </rotation>
        </bone>
        <bone id="1" name="Bone01">
            <position x="-3.95093" y="0" z="0.00265706" />
            <rotation angle="1.5708">
                <axis x="-1" y="-0" z="-0" />
            </rotation>
        </bone>
        <bone id="2" name="Bone02">
            <position x="2.96562" y="-0.0183002" z="0" />
            <rotation angle="0.340339">
                <axis x="-0" y="-0" z="1" />
            </rotation>
        </bone>
        <bone id="3" name="Bone03">
            <position x="2.79479" y="-4.94082e-007" z="0" />
            <rotation angle="0.305433">
                <axis x="-0" y="-0" z="1" />
            </rotation>
        </bone>
        <bone id="4" name="Bone04">
            <position x="1.3291" y="1.80418e-007" z="0" />
            <rotation angle="0">
                <axis x="1" y="0" z="0" />
            </rotation>
        </bone>
    </bones>
    <bonehierarchy>
        <boneparent bone="zzwxy" parent="Bone01" />
        <boneparent bone="Bone02" parent="Bone01" />
        <boneparent bone="Bone03" parent="Bone02" />
        <boneparent bone="Bone04" parent="Bone03" />
    </bonehierarchy>
    <animations>
        <animation name="swim" length="2">
            <tracks>
                <track bone="zzwxy">
                    <keyframes>
                        <keyframe time="0">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" z="0" />
                            </rotate>
                        </keyframe>
                    </keyframes>
                </track>
                <track bone="Bone01">
                    <keyframes>
                        <keyframe time="0">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz="0" />
                            </rotate>
                        </keyframe>
                    </keyframes>
                </track>
                <track bone="Bone02">
                    <keyframes>
                        <keyframe time="0">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" z="0" />
                            </rotate>
                        </keyframe>
                        <keyframe time="1">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0.680678">
                                <axis x="-0" y="-0" z="-1" />
                            </rotate>
                        </keyframe>
                        <keyframe time="2">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" z="0" />
                            </rotate>
                        </keyframe>
                    </keyframes>
                </track>
                <track bone="Bone03">
                    <keyframes>
                        <keyframe time="0">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" z="0" />
                            </rotate>
                        </keyframe>
                        <keyframe time="1">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0.610865">
                                <axis x="-0" y="-0" z="-1" />
                            </rotate>
                        </keyframe>
                        <keyframe time="2">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" z="0" />
                            </rotate>
                        </keyframe>
                    </keyframes>
                </track>
                <track bone="Bone04">
                    <keyframes>
                        <keyframe time="0">
                            <translate x="0" y="0" z="0" />
                            <rotate angle="0">
                                <axis x="1" y="0" z="0" />
                            </rotate>
                        </keyframe>
                    </keyframes>
                </track>
            </tracks>
        </animation>
    </animations>
</skeleton>