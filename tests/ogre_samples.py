"""A hand-written Ogre mesh.xml and skeleton.xml holding one of every element the grammars
read, with line numbers the Ogre tests edit by (`test_ogre.edit`)."""

MESH = """<?xml version="1.0"?>
<mesh>
\t<sharedgeometry vertexcount="4">
\t\t<vertexbuffer positions="true" normals="true" texture_coords="1">
\t\t\t<vertex>
\t\t\t\t<position x="0" y="0" z="0" />
\t\t\t\t<normal x="0" y="0" z="1" />
\t\t\t\t<texcoord u="0" v="0" />
\t\t\t</vertex>
\t\t\t<vertex>
\t\t\t\t<position x="1" y="0" z="0" />
\t\t\t\t<normal x="0" y="0" z="1" />
\t\t\t\t<texcoord u="1" v="0" />
\t\t\t</vertex>
\t\t\t<vertex>
\t\t\t\t<position x="1" y="1" z="0" />
\t\t\t\t<normal x="0" y="0" z="1" />
\t\t\t\t<texcoord u="1" v="1" />
\t\t\t</vertex>
\t\t\t<vertex>
\t\t\t\t<position x="0" y="1" z="0" />
\t\t\t\t<normal x="0" y="0" z="1" />
\t\t\t\t<texcoord u="0" v="1" />
\t\t\t</vertex>
\t\t</vertexbuffer>
\t</sharedgeometry>
\t<submeshes>
\t\t<submesh material="quad" usesharedvertices="true" use32bitindexes="false" operationtype="triangle_list">
\t\t\t<faces count="2">
\t\t\t\t<face v1="0" v2="1" v3="2" />
\t\t\t\t<face v1="0" v2="2" v3="3" />
\t\t\t</faces>
\t\t</submesh>
\t</submeshes>
\t<skeletonlink name="quad.skeleton" />
\t<boneassignments>
\t\t<vertexboneassignment vertexindex="0" boneindex="0" weight="1" />
\t\t<vertexboneassignment vertexindex="1" boneindex="0" weight="0.5" />
\t\t<vertexboneassignment vertexindex="1" boneindex="1" weight="0.5" />
\t\t<vertexboneassignment vertexindex="2" boneindex="1" />
\t\t<vertexboneassignment vertexindex="3" boneindex="1" weight="1" />
\t</boneassignments>
\t<poses>
\t\t<pose target="mesh" index="0" name="lift">
\t\t\t<poseoffset index="2" x="0" y="0" z="1" />
\t\t</pose>
\t</poses>
\t<animations>
\t\t<animation name="wave" length="1">
\t\t\t<tracks>
\t\t\t\t<track target="mesh" index="0" type="pose">
\t\t\t\t\t<keyframes>
\t\t\t\t\t\t<keyframe time="0">
\t\t\t\t\t\t\t<poseref poseindex="0" influence="0" />
\t\t\t\t\t\t</keyframe>
\t\t\t\t\t\t<keyframe time="1">
\t\t\t\t\t\t\t<poseref poseindex="0" influence="1" />
\t\t\t\t\t\t</keyframe>
\t\t\t\t\t</keyframes>
\t\t\t\t</track>
\t\t\t</tracks>
\t\t</animation>
\t</animations>
</mesh>
"""

SKELETON = """<?xml version="1.0"?>
<skeleton blendmode="average">
\t<bones>
\t\t<bone id="0" name="root">
\t\t\t<position x="0" y="0" z="0" />
\t\t\t<rotation angle="0">
\t\t\t\t<axis x="1" y="0" z="0" />
\t\t\t</rotation>
\t\t</bone>
\t\t<bone id="1" name="arm">
\t\t\t<position x="1" y="0" z="0" />
\t\t\t<rotation angle="1.5708">
\t\t\t\t<axis x="0" y="0" z="1" />
\t\t\t</rotation>
\t\t\t<scale factor="1" />
\t\t</bone>
\t\t<bone id="2" name="hand">
\t\t\t<position x="1" y="0" z="0" />
\t\t\t<rotation angle="0">
\t\t\t\t<axis x="1" y="0" z="0" />
\t\t\t</rotation>
\t\t</bone>
\t</bones>
\t<bonehierarchy>
\t\t<boneparent bone="arm" parent="root" />
\t\t<boneparent bone="hand" parent="arm" />
\t</bonehierarchy>
\t<animations>
\t\t<animation name="wave" length="1">
\t\t\t<tracks>
\t\t\t\t<track bone="arm">
\t\t\t\t\t<keyframes>
\t\t\t\t\t\t<keyframe time="0">
\t\t\t\t\t\t\t<translate x="0" y="0" z="0" />
\t\t\t\t\t\t\t<rotate angle="0">
\t\t\t\t\t\t\t\t<axis x="0" y="0" z="1" />
\t\t\t\t\t\t\t</rotate>
\t\t\t\t\t\t</keyframe>
\t\t\t\t\t\t<keyframe time="0.5">
\t\t\t\t\t\t\t<translate x="0" y="1" z="0" />
\t\t\t\t\t\t\t<rotate angle="0.5">
\t\t\t\t\t\t\t\t<axis x="0" y="0" z="1" />
\t\t\t\t\t\t\t</rotate>
\t\t\t\t\t\t\t<scale x="1" y="2" z="1" />
\t\t\t\t\t\t</keyframe>
\t\t\t\t\t</keyframes>
\t\t\t\t</track>
\t\t\t</tracks>
\t\t</animation>
\t</animations>
</skeleton>
"""
