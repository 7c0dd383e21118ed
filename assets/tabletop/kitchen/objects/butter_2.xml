<!-- butter_2: a butter box (as tabletop-object's). A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="butter_2" pos="4.4 2.0 0.5">
    <freejoint name="butter_2"/>
    <geom class="object" size="0.035 0.02 0.015" pos="0 0 0.015" rgba="0.95 0.88 0.3 1"/>
  </body>
</mujocoinclude>
