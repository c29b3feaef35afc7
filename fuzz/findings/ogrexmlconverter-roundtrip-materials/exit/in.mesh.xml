<?xml version="1.0"?>
<mesh>
	<submeshes>
		<submesh material="0" usesharedvertices="false" use32bitindexes="false" operationtype="triangle_list">
			<faces count="1">
				<face v1="0" v2="0" v3="0" />
			</faces>
			<geometry vertexcount="3">
				<vertexbuffer positions="true">
					<vertex>
						<position x="0" y="0" z="0" />
					</vertex>
					<vertex>
						<position x="0" y="0" z="0" />
					</vertex>
					<vertex>
						<position x="0" y="0" z="0" />
					</vertex>
				</vertexbuffer>
			</geometry>
		</submesh>
	</submeshes>
	<submeshnames>
		<submeshname name="0" index="0" />
	</submeshnames>
</mesh>
