<?xml version="1.0"?>
<!-- A robot without any link. -->
<!-- error[urdf::empty] -->
<robot name="r">

</robot>
