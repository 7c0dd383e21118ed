<!-- frying_pan: a frying pan: a shallow round pan, grasped across its rim. A movable object with its origin at the bottom centre; its initial pose comes
     from the task's placement (the pose here is only parked). Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="frying_pan" pos="5.0 2.0 0.5">
    <freejoint name="frying_pan"/>
    <geom class="visual" type="cylinder" size="0.045 0.003" pos="0 0 0.003" material="pan"/>
    <geom class="collision" size="0.036 0.036 0.003" pos="0 0 0.003"/>
    <geom class="object" size="0.003 0.018 0.009" pos="0.0400 0.0000 0.012" euler="0 0 0.0000" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="0.0283 0.0283 0.012" euler="0 0 0.7854" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="0.0000 0.0400 0.012" euler="0 0 1.5708" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="-0.0283 0.0283 0.012" euler="0 0 2.3562" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="-0.0400 0.0000 0.012" euler="0 0 3.1416" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="-0.0283 -0.0283 0.012" euler="0 0 3.9270" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="-0.0000 -0.0400 0.012" euler="0 0 4.7124" material="pan"/>
    <geom class="object" size="0.003 0.018 0.009" pos="0.0283 -0.0283 0.012" euler="0 0 5.4978" material="pan"/>
    <!-- the handle is drawn only: the pan is grasped across its rim -->
    <geom class="visual" type="capsule" size="0.008 0.04" pos="0.09 0 0.02" euler="0 1.5708 0" material="pan_handle"/>
    <site name="frying_pan_support" class="region" pos="0 0 0.006" size="0.03 0.03 0.001"/>
  </body>
</mujocoinclude>
