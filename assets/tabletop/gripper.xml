<!-- A two-finger gripper driven in Cartesian space by six actuated joints (slides x, y, z, then
     hinges yaw, pitch, roll about its own origin). The joint servos (gripper_control.xml) are
     force-limited, so contacts stay physical and grasps can slip. Fingers point down (-z of the gripper frame) at zero
     rotation and close along the gripper's y axis. Goes inside <worldbody>. -->
<mujocoinclude>
  <body name="gripper" pos="0.08 0 1.1">
    <!-- joint values are offsets from this home pose; the ranges are the workspace -->
    <joint name="gripper_x" type="slide" axis="1 0 0" limited="true" range="-0.6 0.45" damping="5"/>
    <joint name="gripper_y" type="slide" axis="0 1 0" limited="true" range="-0.65 0.65" damping="5"/>
    <joint name="gripper_z" type="slide" axis="0 0 1" limited="true" range="-0.3 0.45" damping="5"/>
    <joint name="gripper_yaw" type="hinge" axis="0 0 1" limited="true" range="-3.3 3.3" damping="0.05"
           armature="0.01"/>
    <joint name="gripper_pitch" type="hinge" axis="0 1 0" limited="true" range="-1.4 1.4" damping="0.05"
           armature="0.01"/>
    <joint name="gripper_roll" type="hinge" axis="1 0 0" limited="true" range="-1.4 1.4" damping="0.05"
           armature="0.01"/>
    <inertial pos="0 0 0" mass="0.6" diaginertia="0.004 0.004 0.004"/>
    <geom name="palm" class="object" size="0.02 0.07 0.015" material="gripper"/>
    <geom name="wrist" class="visual" type="cylinder" size="0.022 0.03" pos="0 0 0.045" material="gripper"/>
    <!-- looks down between the fingers; image up = gripper +x -->
    <camera name="eye_in_hand" pos="0 0 -0.017" xyaxes="0 -1 0 1 0 0" fovy="75"/>
    <!-- the end-effector point: between the finger pads, 1.5 cm above the tips -->
    <site name="ee" pos="0 0 -0.09" size="0.004" group="4"/>
    <body name="finger_left" pos="0 0 -0.015">
      <joint name="finger_left" type="slide" axis="0 1 0" limited="true" range="0 0.05" damping="60"
             armature="0.005"/>
      <geom name="finger_left" class="finger" size="0.01 0.006 0.045" pos="0 0.006 -0.045"/>
    </body>
    <body name="finger_right" pos="0 0 -0.015">
      <joint name="finger_right" type="slide" axis="0 1 0" limited="true" range="-0.05 0" damping="60"
             armature="0.005"/>
      <geom name="finger_right" class="finger" size="0.01 0.006 0.045" pos="0 -0.006 -0.045"/>
    </body>
  </body>
</mujocoinclude>
