<?xml version="1.0"?>
<conf>
  <camera>
    <px>700</px>
    <py>700.5</py>
    <u0>320</u0>
    <v0>2.4e2</v0>
  </camera>
</conf>
