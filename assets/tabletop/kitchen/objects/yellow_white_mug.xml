<!-- yellow_white_mug: a yellow and white mug: a cylinder with a handle (drawn), colliding as a box. A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="yellow_white_mug" pos="6.2 2.0 0.5">
    <freejoint name="yellow_white_mug"/>
    <geom class="visual" type="cylinder" size="0.03 0.04" pos="0 0 0.04" material="yellow_ceramic"/>
    <geom class="visual" type="cylinder" size="0.0305 0.006" pos="0 0 0.006" material="white_ceramic"/>
    <geom class="visual" type="box" size="0.006 0.004 0.022" pos="0.036 0 0.042" material="yellow_ceramic"/>
    <geom class="collision" size="0.024 0.024 0.04" pos="0 0 0.04"/>
  </body>
</mujocoinclude>
