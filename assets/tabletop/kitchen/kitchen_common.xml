<!-- What the kitchen scenes add to ../common.xml: larger contact and constraint sizes (scene 2's four
     bowls and the plate make about 120 contacts at once, and expert_test keeps 4x headroom) and
     the kitchen's materials. Goes at the top level, after ../common.xml. -->
<mujocoinclude>
  <size njmax="1500" nconmax="600"/>
  <asset>
    <material name="bowl" rgba="0.13 0.13 0.15 1" specular="0.3"/>
    <material name="plate" rgba="0.93 0.93 0.9 1" specular="0.2"/>
    <material name="stove" rgba="0.2 0.2 0.22 1" specular="0.2"/>
    <material name="bottle" rgba="0.12 0.4 0.2 1" specular="0.5" shininess="0.6"/>
    <material name="appliance" rgba="0.85 0.86 0.88 1" specular="0.3"/>
    <material name="glass" rgba="0.15 0.17 0.2 1" specular="0.6" shininess="0.7"/>
    <material name="white_ceramic" rgba="0.95 0.95 0.93 1" specular="0.3"/>
    <material name="yellow_ceramic" rgba="0.95 0.8 0.2 1" specular="0.3"/>
    <material name="pan" rgba="0.25 0.25 0.27 1" specular="0.4"/>
    <material name="pan_handle" rgba="0.1 0.08 0.06 1" specular="0.1"/>
    <material name="moka" rgba="0.7 0.7 0.72 1" specular="0.6" shininess="0.6"/>
    <material name="moka_dark" rgba="0.1 0.1 0.1 1" specular="0.2"/>
  </asset>
</mujocoinclude>
