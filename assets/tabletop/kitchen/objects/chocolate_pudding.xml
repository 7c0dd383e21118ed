<!-- chocolate_pudding: a chocolate pudding box (as tabletop-object's). A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="chocolate_pudding" pos="4.7 2.0 0.5">
    <freejoint name="chocolate_pudding"/>
    <geom class="object" size="0.03 0.0225 0.025" pos="0 0 0.025" rgba="0.45 0.25 0.6 1"/>
  </body>
</mujocoinclude>
