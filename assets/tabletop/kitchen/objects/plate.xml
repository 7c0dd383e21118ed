<!-- plate: a plate (as tabletop-goal's). A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="plate" pos="3.2 2.0 0.5">
    <freejoint name="plate"/>
    <geom class="visual" type="cylinder" size="0.07 0.008" pos="0 0 0.008" material="plate"/>
    <geom class="collision" size="0.058 0.058 0.008" pos="0 0 0.008"/>
    <site name="plate_support" class="region" pos="0 0 0.016" size="0.04 0.04 0.001"/>
  </body>
</mujocoinclude>
