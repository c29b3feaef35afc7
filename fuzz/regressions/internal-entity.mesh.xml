<?xml version="1.0"?>
<!DOCTYPE mesh [<!ENTITY e "x">]>
<mesh><submeshes><submesh material="&e;" usesharedvertices="false"/></submeshes></mesh>
