<?xml version="1.0"?>
<!-- A `<link>` element that is never closed. -->
<!-- error[urdf::xml] -->
<robot name="r">
  <link name="a">
</robot>
