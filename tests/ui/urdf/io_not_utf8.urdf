<?xml version="1.0"?>
<!-- A file that is not UTF-8 text cannot be read. -->
<!-- error[urdf::io] -->
<robot name="r">
  <link name="ÿ"/>
</robot>
