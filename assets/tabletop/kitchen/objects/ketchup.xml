<!-- ketchup: a ketchup bottle (as tabletop-object's). A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="ketchup" pos="3.8 2.0 0.5">
    <freejoint name="ketchup"/>
    <geom class="object" size="0.025 0.017 0.0625" pos="0 0 0.0625" rgba="0.8 0.1 0.5 1"/>
  </body>
</mujocoinclude>
