<?xml version="1.0"?>
<!DOCTYPE skeleton [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<skeleton><bones><bone id="0" name="&xxe;"><position x="0" y="0" z="0"/><rotation angle="0"><axis x="1" y="0" z="0"/></rotation></bone></bones></skeleton>
