<!-- tabletop-kitchen scene 9 (after LIBERO-90's KITCHEN_SCENE9): a stove, a two-layer shelf (the cabinet shelf), a frying pan and a white bowl. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene9">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="frying_pan_init_region" class="region" pos="0.12 -0.02 0.795" size="0.025 0.025 0.005"/>
    <site name="white_bowl_init_region" class="region" pos="0.18 0.24 0.795" size="0.025 0.025 0.005"/>
    <body name="stove" pos="-0.22 -0.26 0.8">
      <include file="stove.xml"/>
    </body>
    <body name="shelf" pos="-0.3 0.22 0.8">
      <include file="shelf.xml"/>
    </body>
    <include file="objects/frying_pan.xml"/>
    <include file="objects/white_bowl.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
