<!-- Servos of the gripper: position servos on the six Cartesian joints (the damping of those joints
     is the servos' velocity gain, about critical) and on the two fingers, all force-limited. -->
<mujocoinclude>
  <actuator>
    <position name="gripper_x" joint="gripper_x" kp="8000" ctrllimited="true" ctrlrange="-0.6 0.45"
              forcelimited="true" forcerange="-40 40"/>
    <position name="gripper_y" joint="gripper_y" kp="8000" ctrllimited="true" ctrlrange="-0.65 0.65"
              forcelimited="true" forcerange="-40 40"/>
    <position name="gripper_z" joint="gripper_z" kp="8000" ctrllimited="true" ctrlrange="-0.3 0.45"
              forcelimited="true" forcerange="-40 40"/>
    <position name="gripper_yaw" joint="gripper_yaw" kp="60" ctrllimited="true" ctrlrange="-3.3 3.3"
              forcelimited="true" forcerange="-4 4"/>
    <position name="gripper_pitch" joint="gripper_pitch" kp="60" ctrllimited="true" ctrlrange="-1.4 1.4"
              forcelimited="true" forcerange="-4 4"/>
    <position name="gripper_roll" joint="gripper_roll" kp="60" ctrllimited="true" ctrlrange="-1.4 1.4"
              forcelimited="true" forcerange="-4 4"/>
    <position name="finger_left" joint="finger_left" kp="300" ctrllimited="true" ctrlrange="-0.01 0.05"
              forcelimited="true" forcerange="-10 10"/>
    <position name="finger_right" joint="finger_right" kp="300" ctrllimited="true" ctrlrange="-0.05 0.01"
              forcelimited="true" forcerange="-10 10"/>
  </actuator>
</mujocoinclude>
