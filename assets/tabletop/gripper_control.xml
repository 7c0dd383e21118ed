<!-- Servos of the gripper. Each Cartesian joint has a position servo (kp) and a velocity servo (kv,
     fed the target's velocity, so tracking a moving target has no lag), both force-limited: a
     blocked gripper pushes with at most 60 N / 8 Nm. The fingers are force-limited position servos
     (a grasp holds by friction and can slip). kv is about critical damping for the gripper's mass
     (0.65 kg) and rotational inertia (0.014 kg m^2 with armature). -->
<mujocoinclude>
  <actuator>
    <position name="gripper_x" joint="gripper_x" kp="2000" ctrllimited="true" ctrlrange="-0.6 0.45"
              forcelimited="true" forcerange="-30 30"/>
    <position name="gripper_y" joint="gripper_y" kp="2000" ctrllimited="true" ctrlrange="-0.65 0.65"
              forcelimited="true" forcerange="-30 30"/>
    <position name="gripper_z" joint="gripper_z" kp="2000" ctrllimited="true" ctrlrange="-0.3 0.45"
              forcelimited="true" forcerange="-30 30"/>
    <position name="gripper_yaw" joint="gripper_yaw" kp="60" ctrllimited="true" ctrlrange="-3.3 3.3"
              forcelimited="true" forcerange="-4 4"/>
    <position name="gripper_pitch" joint="gripper_pitch" kp="60" ctrllimited="true" ctrlrange="-1.4 1.4"
              forcelimited="true" forcerange="-4 4"/>
    <position name="gripper_roll" joint="gripper_roll" kp="60" ctrllimited="true" ctrlrange="-1.4 1.4"
              forcelimited="true" forcerange="-4 4"/>
    <velocity name="gripper_x_vel" joint="gripper_x" kv="72" ctrllimited="true" ctrlrange="-2 2"
              forcelimited="true" forcerange="-30 30"/>
    <velocity name="gripper_y_vel" joint="gripper_y" kv="72" ctrllimited="true" ctrlrange="-2 2"
              forcelimited="true" forcerange="-30 30"/>
    <velocity name="gripper_z_vel" joint="gripper_z" kv="72" ctrllimited="true" ctrlrange="-2 2"
              forcelimited="true" forcerange="-30 30"/>
    <velocity name="gripper_yaw_vel" joint="gripper_yaw" kv="1.8" ctrllimited="true" ctrlrange="-20 20"
              forcelimited="true" forcerange="-4 4"/>
    <velocity name="gripper_pitch_vel" joint="gripper_pitch" kv="1.8" ctrllimited="true" ctrlrange="-20 20"
              forcelimited="true" forcerange="-4 4"/>
    <velocity name="gripper_roll_vel" joint="gripper_roll" kv="1.8" ctrllimited="true" ctrlrange="-20 20"
              forcelimited="true" forcerange="-4 4"/>
    <position name="finger_left" joint="finger_left" kp="300" ctrllimited="true" ctrlrange="-0.01 0.05"
              forcelimited="true" forcerange="-10 10"/>
    <position name="finger_right" joint="finger_right" kp="300" ctrllimited="true" ctrlrange="-0.05 0.01"
              forcelimited="true" forcerange="-10 10"/>
  </actuator>
</mujocoinclude>
