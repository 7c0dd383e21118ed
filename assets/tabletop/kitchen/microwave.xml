<!-- A microwave: a box 0.22 deep, 0.32 wide, 0.24 tall, open to the front (+x), closed by a door
     on a vertical hinge at its -y edge. The door opens toward +x (joint microwave_door, 0 closed
     .. 1.75 rad); its handle is a fin on the door's top edge near the free end, grasped from above.
     The heating region is the cavity (an In region). Goes inside <body name="microwave" pos=...>. -->
<mujocoinclude>
  <geom class="fixture" size="0.11 0.16 0.008" pos="0 0 0.008" material="appliance"/>
  <geom class="fixture" size="0.11 0.16 0.008" pos="0 0 0.232" material="appliance"/>
  <geom class="fixture" size="0.11 0.008 0.108" pos="0 0.152 0.12" material="appliance"/>
  <geom class="fixture" size="0.11 0.008 0.108" pos="0 -0.152 0.12" material="appliance"/>
  <geom class="fixture" size="0.008 0.144 0.108" pos="-0.102 0 0.12" material="appliance"/>
  <site name="microwave_heating_region" class="region" pos="0.0 0.0 0.06" size="0.09 0.13 0.05"/>
  <body name="microwave_door" pos="0.116 -0.16 0">
    <joint name="microwave_door" type="hinge" axis="0 0 -1" limited="true" range="0 1.75" damping="0.3"
           frictionloss="0.05" armature="0.01"/>
    <geom class="moving_fixture" size="0.006 0.16 0.12" pos="0 0.16 0.12" material="glass"/>
    <geom name="microwave_door_handle" class="moving_fixture" size="0.02 0.006 0.02" pos="0.012 0.29 0.26"
          material="metal"/>
  </body>
</mujocoinclude>
