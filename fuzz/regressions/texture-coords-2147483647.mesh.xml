<?xml version="1.0"?>
<mesh>
	<sharedgeometry vertexcount="4">
		<vertexbuffer positions="true" normals="true" texture_coords="2147483647">
			<vertex>
				<position x="0" y="0" z="0" />
				<normal x="0" y="0" z="1" />
				<texcoord u="0" v="0" />
			</vertex>
			<vertex>
				<position x="1" y="0" z="0" />
				<normal x="0" y="0" z="1" />
				<texcoord u="1" v="0" />
			</vertex>
			<vertex>
				<position x="1" y="1" z="0" />
				<normal x="0" y="0" z="1" />
				<texcoord u="1" v="1" />
			</vertex>
			<vertex>
				<position x="0" y="1" z="0" />
				<normal x="0" y="0" z="1" />
				<texcoord u="0" v="1" />
			</vertex>
		</vertexbuffer>
	</sharedgeometry>
	<submeshes>
		<submesh material="quad" usesharedvertices="true" use32bitindexes="false" operationtype="triangle_list">
			<faces count="2">
				<face v1="0" v2="1" v3="2" />
				<face v1="0" v2="2" v3="3" />
			</faces>
		</submesh>
	</submeshes>
	<skeletonlink name="quad.skeleton" />
	<boneassignments>
		<vertexboneassignment vertexindex="0" boneindex="0" weight="1" />
		<vertexboneassignment vertexindex="1" boneindex="0" weight="0.5" />
		<vertexboneassignment vertexindex="1" boneindex="1" weight="0.5" />
		<vertexboneassignment vertexindex="2" boneindex="1" />
		<vertexboneassignment vertexindex="3" boneindex="1" weight="1" />
	</boneassignments>
	<poses>
		<pose target="mesh" index="0" name="lift">
			<poseoffset index="2" x="0" y="0" z="1" />
		</pose>
	</poses>
	<animations>
		<animation name="wave" length="1">
			<tracks>
				<track target="mesh" index="0" type="pose">
					<keyframes>
						<keyframe time="0">
							<poseref poseindex="0" influence="0" />
						</keyframe>
						<keyframe time="1">
							<poseref poseindex="0" influence="1" />
						</keyframe>
					</keyframes>
				</track>
			</tracks>
		</animation>
	</animations>
</mesh>
