<?xml version="1.0"?>
<skeleton blendmode="average">
	<bones>
		<bone id="0" name="Joint1">
			<position x="0" y="51.5913" z="-0.0159202" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="1" name="Joint2">
			<position x="1.25659" y="-6.37357" z="-3.36696" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="2" name="Joint3">
			<position x="-1.37845" y="-21.1802" z="-4.04035" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="3" name="Joint4">
			<position x="-0.132187" y="-22.3265" z="-2.02017" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="4" name="Joint5">
			<position x="8.93628" y="-0.380359" z="0" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="5" name="Joint6">
			<position x="1.25659" y="-6.59769" z="3.81589" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="6" name="Joint7">
			<position x="-1.37845" y="-20.5078" z="3.59142" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="7" name="Joint8">
			<position x="-0.143204" y="-22.8124" z="2.24464" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="8" name="Joint9">
			<position x="8.93972" y="-0.168111" z="0.224463" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="9" name="Joint10">
			<position x="2.59993" y="7.38522" z="0.224464" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="10" name="Joint11">
			<position x="-2.60406" y="10.1826" z="0.224464" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="11" name="Joint12">
			<position x="0" y="10.5338" z="0" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="12" name="Joint13">
			<position x="0" y="-1.12062" z="-14.8146" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="13" name="Joint14">
			<position x="-3.68851" y="-12.335" z="-0.897854" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="14" name="Joint15">
			<position x="15.6188" y="-13.2904" z="-6.50945" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="15" name="Joint16">
			<position x="0" y="-0.896494" z="13.2434" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="16" name="Joint17">
			<position x="-3.68851" y="-12.7833" z="2.24464" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
		<bone id="17" name="Joint18">
			<position x="15.6188" y="-13.5145" z="6.73391" />
			<rotation angle="0">
				<axis x="1" y="0" z="0" />
			</rotation>
		</bone>
	</bones>
	<bonehierarchy>
		<boneparent bone="Joint2" parent="Joint1" />
		<boneparent bone="Joint3" parent="Joint2" />
		<boneparent bone="Joint4" parent="Joint3" />
		<boneparent bone="Joint5" parent="Joint4" />
		<boneparent bone="Joint6" parent="Joint1" />
		<boneparent bone="Joint7" parent="Joint6" />
		<boneparent bone="Joint8" parent="Joint7" />
		<boneparent bone="Joint9" parent="Joint8" />
		<boneparent bone="Joint10" parent="Joint1" />
		<boneparent bone="Joint11" parent="Joint10" />
		<boneparent bone="Joint12" parent="Joint11" />
		<boneparent bone="Joint13" parent="Joint11" />
		<boneparent bone="Joint14" parent="Joint13" />
		<boneparent bone="Joint15" parent="Joint14" />
		<boneparent bone="Joint16" parent="Joint11" />
		<boneparent bone="Joint17" parent="Joint16" />
		<boneparent bone="Joint18" parent="Joint17" />
	</bonehierarchy>
	<animations>
		<animation name="Die" length="0.541667">
			<tracks>
				<track bone="Joint1">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-10.3369" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="-45.4042" y="-11.4903" z="0" />
							<rotate angle="0.858638">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="-71.4441" y="-45.7615" z="0" />
							<rotate angle="1.51744">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-71.4121" y="-45.1504" z="0" />
							<rotate angle="1.51744">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="-73.377" y="-46.4263" z="0" />
							<rotate angle="1.51744">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.5">
							<translate x="-82.8014" y="-45.1663" z="0" />
							<rotate angle="1.51744">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="-82.8014" y="-45.1663" z="0" />
							<rotate angle="1.51744">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint2">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.19435">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.102357">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.102357">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint3">
					<keyframes>
						<keyframe time="0">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436304">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.375247">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.375247">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.5">
							<translate x="10.7524" y="0.283351" z="0" />
							<rotate angle="0.0162092">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="10.7524" y="0.283351" z="0" />
							<rotate angle="0.0162092">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint4">
					<keyframes>
						<keyframe time="0">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.265361">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint5">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint6">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.44034">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.143634">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.143634">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint7">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.253074">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.253074">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.5">
							<translate x="5.88073" y="-0.625497" z="0" />
							<rotate angle="0.105966">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="5.88073" y="-0.625497" z="0" />
							<rotate angle="0.105966">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint8">
					<keyframes>
						<keyframe time="0">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.379318">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint9">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint10">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.471242">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint11">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.020403">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint12">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint13">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.12795">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.354842">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint14">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.289853">
								<axis x="-0.0725245" y="-0.689929" z="0.720235" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.650294">
								<axis x="0.0956146" y="-0.2987" z="-0.949545" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.650294">
								<axis x="0.0956146" y="-0.2987" z="-0.949545" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint15">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint16">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.293385">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint17">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.314944">
								<axis x="0.078354" y="0.745389" z="0.662009" />
							</rotate>
						</keyframe>
						<keyframe time="0.25">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.66153">
								<axis x="-0.110335" y="0.344685" z="-0.932212" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.66153">
								<axis x="-0.110335" y="0.344685" z="-0.932212" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint18">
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
		<animation name="Idle" length="2.83333">
			<tracks>
				<track bone="Joint1">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint2">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint7">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint8">
					<keyframes>
						<keyframe time="0">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint9">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint10">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165809">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.27528">
								<axis x="-0.061061" y="-0.854469" z="-0.515902" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.30544">
								<axis x="0.0551701" y="0.903031" z="-0.426019" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint11">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.020403">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.464855">
								<axis x="-0.0428709" y="0.981906" z="-0.184453" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.352233">
								<axis x="-0.195341" y="-0.968925" z="0.15174" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.123183">
								<axis x="-0.485483" y="-0.783267" z="0.388327" />
							</rotate>
						</keyframe>
						<keyframe time="2">
				" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.329536">
								<axis x="-0.0797277" y="-0.605592" z="0.791772" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.209266">
								<axis x="-0.0284455" y="-0.958848" z="0.282491" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.201201">
								<axis x="-0.0069916" y="-0.997562" z="0.0694328" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200847">
								<axis x="-0.00367714" y="-0.999326" z="0.0365171" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint15">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint16">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint17">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.26528">
								<axis x="-0.0542564" y="0.887084" z="-0.458409" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.275634">
								<axis x="0.0612748" y="0.853361" z="0.517707" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.259016">
								<axis x="0.0490449" y="0.908782" z="0.414378" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.24934">
								<axis x="0.0386303" y="0.944447" z="0.326385" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint18">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.375">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="2.83333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
			</tracks>
		</animation>
		<animation name="Shoot" length="0.541667">
			<tracks>
				<track bone="Joint1">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint2">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint3">
					<keyframes>
						<keyframe time="0">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436304">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436304">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436304">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436358">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436304">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint4">
					<keyframes>
						<keyframe time="0">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint5">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint6">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint7">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.12795">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint14">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.329536">
								<axis x="-0.0797276" y="-0.605591" z="0.791772" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.329536">
								<axis x="-0.0797276" y="-0.605591" z="0.791772" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-3.8399" y="1.48416" z="0.592931" />
							<rotate angle="0.329536">
								<axis x="-0.0797276" y="-0.605591" z="0.791772" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint15">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint16">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.570445">
								<axis x="-0.0431331" y="0.148903" z="0.987911" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.570445">
								<axis x="-0.0431331" y="0.148903" z="0.987911" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-1.1664" y="-0.510983" z="-0.0238013" />
							<rotate angle="0.570445">
								<axis x="-0.0431331" y="0.148903" z="0.987911" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint17">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.378342">
								<axis x="0.0923884" y="0.618185" z="0.780585" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.378342">
								<axis x="0.0923884" y="0.618185" z="0.780585" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="-3.88826" y="1.41469" z="-0.423364" />
							<rotate angle="0.378342">
								<axis x="0.0923884" y="0.618185" z="0.780584" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint18">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.208333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.291667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.541667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
			</tracks>
		</animation>
		<animation name="Slump" length="0.75">
			<tracks>
				<track bone="Joint1">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint2">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint3">
					<keyframes>
						<keyframe time="0">
							<translate x="4.83928" y="0.187507" z="0" />
							<rotate angle="0.0436304">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint4">
					<keyframes>
						<keyframe time="0">
							<translate x="0.0512495" y="0.716218" z="0" />
							<rotate angle="0.101159">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint5">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint6">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint7">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.165806">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint8">
					<keyframes>
						<keyframe time="0">
							<translate x="-2.08179" y="0.980345" z="0" />
							<rotate angle="0.0128075">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint9">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint10">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="2.71333" y="-1.85927" z="0" />
							<rotate angle="0.829034">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint11">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.020403">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.201744">
								<axis x="-0.0101492" y="0.100792" z="-0.994856" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint12">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0.691978" y="-0.965961" z="0.009907" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint13">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.12795">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="1.05297">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint14">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.200714">
								<axis x="0" y="-1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="1.04807">
								<axis x="-0.0681203" y="-0.496157" z="-0.865556" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint15">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint16">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.991516">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint17">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="1.06128">
								<axis x="0.0486674" y="0.512912" z="-0.85706" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint18">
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
		<animation name="Walk" length="1.20833">
			<tracks>
				<track bone="Joint1">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="1.64519" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="2.05655" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint2">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.462512">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-0.0305598" y="-0.118166" z="0" />
							<rotate angle="0.395203">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="-0.0910812" y="-0.352185" z="0" />
							<rotate angle="0.261903">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="-0.214233" y="-0.828377" z="0" />
							<rotate angle="0.00934138">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="-0.324891" y="-1.25626" z="0" />
							<rotate angle="0.253074">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="-0.295704" y="-1.1434" z="0" />
							<rotate angle="0.188788">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="-0.244575" y="-0.945701" z="0" />
							<rotate angle="0.0761765">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="-0.139116" y="-0.53792" z="0" />
							<rotate angle="0.156103">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.462512">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint3">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-1.36968" y="-3.01812" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="1.42331" y="0.893713" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.575959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0.239706" y="1.70741" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint4">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-1.51182" y="1.26961" z="0" />
							<rotate angle="0.398358">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="-2.38702" y="-1.27215" z="0" />
							<rotate angle="0.267113">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="-1.89999" y="-0.98194" z="0" />
							<rotate angle="0.0277679">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.218166">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0.131791" y="-0.0782161" z="0" />
							<rotate angle="0.210844">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0.131312" y="-0.0779318" z="0" />
							<rotate angle="0.336777">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0.0787951" y="-0.0467638" z="0" />
							<rotate angle="0.126136">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint5">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint6">
					<keyframes>
						<keyframe time="0">
							<translate x="-0.530273" y="-1.58482" z="0" />
							<rotate angle="0.322887">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="-0.521397" y="-1.5583" z="0" />
							<rotate angle="0.261324">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="-0.50382" y="-1.50576" z="0" />
							<rotate angle="0.139403">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="-0.468053" y="-1.39887" z="0" />
							<rotate angle="0.108689">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="-0.435915" y="-1.30282" z="0" />
							<rotate angle="0.331612">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="-0.444392" y="-1.32815" z="0" />
							<rotate angle="0.272814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="-0.459241" y="-1.37253" z="0" />
							<rotate angle="0.169814">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="-0.489869" y="-1.46407" z="0" />
							<rotate angle="0.0426353">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="-0.530273" y="-1.58482" z="0" />
							<rotate angle="0.322887">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint7">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.139627">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.139627">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="1.67105" y="2.46946" z="0" />
							<rotate angle="0.349065">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="1.28559" y="3.04305" z="0" />
							<rotate angle="0.139626">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="1.87096" y="2.70267" z="0" />
							<rotate angle="0.0610863">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.139627">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.139627">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="-1.07564" y="-1.92251" z="0" />
							<rotate angle="0.139627">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.139627">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint8">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.130901">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.110381">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.208896">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0129556">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0872659">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="-2.16547" y="-0.291157" z="0" />
							<rotate angle="0.381826">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="-2.10042" y="0.182387" z="0" />
							<rotate angle="0.326958">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="-1.1403" y="1.10163" z="0" />
							<rotate angle="0.0979853">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.130901">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint9">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint10">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0959959">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint11">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.148353">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.100743">
								<axis x="0" y="1" z="0" />
					/>
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint16">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.375246">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.335845">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.257815">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0990362">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0436358">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.00601994">
								<axis x="0" y="0" z="-1" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.0664918">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.199475">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.375246">
								<axis x="0" y="0" z="1" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint17">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
							<translate x="0" y="0" z="0" />
							<rotate angle="0.235619">
								<axis x="0" y="1" z="0" />
							</rotate>
						</keyframe>
					</keyframes>
				</track>
				<track bone="Joint18">
					<keyframes>
						<keyframe time="0">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.0833333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.166667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.333333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.583333">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.666667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.75">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="0.916667">
							<translate x="0" y="0" z="0" />
							<rotate angle="0">
								<axis x="1" y="0" z="0" />
							</rotate>
						</keyframe>
						<keyframe time="1.20833">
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
