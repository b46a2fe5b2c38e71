<?xml version="1.0"?>
<!-- Shadow Dexterous Hand right, 22 finger joints, wrist fixed (palm is the base), written for the CoToGrasp SDK from public kinematic facts (sr_description values); primitive collision geometry (capsules as cylinder + 2 spheres). See README.md for provenance. -->
<robot name="shadow_hand_right">
  <link name="palm">
    <inertial><origin xyz="0.011 0 0.038" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.0002524" ixy="0" ixz="0" iyy="0.000425" iyz="0" izz="0.0001972"/></inertial>
    <visual><origin xyz="0.011 0 0.038" rpy="0 0 0"/><geometry><box size="0.064 0.0222 0.098"/></geometry></visual>
    <collision><origin xyz="0.011 0 0.038" rpy="0 0 0"/><geometry><box size="0.064 0.0222 0.098"/></geometry></collision>
    <visual><origin xyz="-0.032 0 0.014" rpy="0 0 0"/><geometry><box size="0.022 0.0222 0.05"/></geometry></visual>
    <collision><origin xyz="-0.032 0 0.014" rpy="0 0 0"/><geometry><box size="0.022 0.0222 0.05"/></geometry></collision>
  </link>
  <link name="ffknuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="FFJ4" type="revolute">
    <parent link="palm"/>
    <child link="ffknuckle"/>
    <origin xyz="0.033 0 0.095" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3491" upper="0.3491" effort="2" velocity="2"/>
  </joint>
  <link name="ffproximal">
    <inertial><origin xyz="0 0 0.0225" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1.156e-05" ixy="0" ixz="0" iyy="1.156e-05" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></visual>
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="FFJ3" type="revolute">
    <parent link="ffknuckle"/>
    <child link="ffproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2618" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="ffmiddle">
    <inertial><origin xyz="0 0 0.0125" rpy="0 0 0"/><mass value="0.017"/><inertia ixx="2.749e-06" ixy="0" ixz="0" iyy="2.749e-06" iyz="0" izz="7.344e-07"/></inertial>
    <visual><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></visual>
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
    <visual><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
  </link>
  <joint name="FFJ2" type="revolute">
    <parent link="ffproximal"/>
    <child link="ffmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="ffdistal">
    <inertial><origin xyz="0 0 0.012" rpy="0 0 0"/><mass value="0.012"/><inertia ixx="1.643e-06" ixy="0" ixz="0" iyy="1.643e-06" iyz="0" izz="3.976e-07"/></inertial>
    <visual><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></visual>
    <collision><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
    <visual><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
  </link>
  <joint name="FFJ1" type="revolute">
    <parent link="ffmiddle"/>
    <child link="ffdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="fftip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="FFtip" type="fixed">
    <parent link="ffdistal"/>
    <child link="fftip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="mfknuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="MFJ4" type="revolute">
    <parent link="palm"/>
    <child link="mfknuckle"/>
    <origin xyz="0.011 0 0.099" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.3491" upper="0.3491" effort="2" velocity="2"/>
  </joint>
  <link name="mfproximal">
    <inertial><origin xyz="0 0 0.0225" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1.156e-05" ixy="0" ixz="0" iyy="1.156e-05" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></visual>
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="MFJ3" type="revolute">
    <parent link="mfknuckle"/>
    <child link="mfproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2618" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="mfmiddle">
    <inertial><origin xyz="0 0 0.0125" rpy="0 0 0"/><mass value="0.017"/><inertia ixx="2.749e-06" ixy="0" ixz="0" iyy="2.749e-06" iyz="0" izz="7.344e-07"/></inertial>
    <visual><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></visual>
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
    <visual><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
  </link>
  <joint name="MFJ2" type="revolute">
    <parent link="mfproximal"/>
    <child link="mfmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="mfdistal">
    <inertial><origin xyz="0 0 0.012" rpy="0 0 0"/><mass value="0.012"/><inertia ixx="1.643e-06" ixy="0" ixz="0" iyy="1.643e-06" iyz="0" izz="3.976e-07"/></inertial>
    <visual><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></visual>
    <collision><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
    <visual><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
  </link>
  <joint name="MFJ1" type="revolute">
    <parent link="mfmiddle"/>
    <child link="mfdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="mftip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="MFtip" type="fixed">
    <parent link="mfdistal"/>
    <child link="mftip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="rfknuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="RFJ4" type="revolute">
    <parent link="palm"/>
    <child link="rfknuckle"/>
    <origin xyz="-0.011 0 0.095" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3491" upper="0.3491" effort="2" velocity="2"/>
  </joint>
  <link name="rfproximal">
    <inertial><origin xyz="0 0 0.0225" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1.156e-05" ixy="0" ixz="0" iyy="1.156e-05" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></visual>
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="RFJ3" type="revolute">
    <parent link="rfknuckle"/>
    <child link="rfproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2618" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="rfmiddle">
    <inertial><origin xyz="0 0 0.0125" rpy="0 0 0"/><mass value="0.017"/><inertia ixx="2.749e-06" ixy="0" ixz="0" iyy="2.749e-06" iyz="0" izz="7.344e-07"/></inertial>
    <visual><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></visual>
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
    <visual><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
  </link>
  <joint name="RFJ2" type="revolute">
    <parent link="rfproximal"/>
    <child link="rfmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="rfdistal">
    <inertial><origin xyz="0 0 0.012" rpy="0 0 0"/><mass value="0.012"/><inertia ixx="1.643e-06" ixy="0" ixz="0" iyy="1.643e-06" iyz="0" izz="3.976e-07"/></inertial>
    <visual><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></visual>
    <collision><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
    <visual><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
  </link>
  <joint name="RFJ1" type="revolute">
    <parent link="rfmiddle"/>
    <child link="rfdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="rftip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="RFtip" type="fixed">
    <parent link="rfdistal"/>
    <child link="rftip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="lfmetacarpal">
    <inertial><origin xyz="-0.0005 0 0.0333" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="7.482e-06" ixy="0" ixz="0" iyy="7.153e-06" iyz="0" izz="2.135e-06"/></inertial>
    <visual><origin xyz="-0.0005 0 0.0333" rpy="0 0 0"/><geometry><box size="0.019 0.0222 0.05"/></geometry></visual>
    <collision><origin xyz="-0.0005 0 0.0333" rpy="0 0 0"/><geometry><box size="0.019 0.0222 0.05"/></geometry></collision>
  </link>
  <joint name="LFJ5" type="revolute">
    <parent link="palm"/>
    <child link="lfmetacarpal"/>
    <origin xyz="-0.033 0 0.02071" rpy="0 0 0"/>
    <axis xyz="0.573576 0 0.819152"/>
    <limit lower="0" upper="0.7854" effort="2" velocity="2"/>
  </joint>
  <link name="lfknuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="LFJ4" type="revolute">
    <parent link="lfmetacarpal"/>
    <child link="lfknuckle"/>
    <origin xyz="0 0 0.06579" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3491" upper="0.3491" effort="2" velocity="2"/>
  </joint>
  <link name="lfproximal">
    <inertial><origin xyz="0 0 0.0225" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="1.156e-05" ixy="0" ixz="0" iyy="1.156e-05" iyz="0" izz="2e-06"/></inertial>
    <visual><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></visual>
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.045"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="LFJ3" type="revolute">
    <parent link="lfknuckle"/>
    <child link="lfproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2618" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="lfmiddle">
    <inertial><origin xyz="0 0 0.0125" rpy="0 0 0"/><mass value="0.017"/><inertia ixx="2.749e-06" ixy="0" ixz="0" iyy="2.749e-06" iyz="0" izz="7.344e-07"/></inertial>
    <visual><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></visual>
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.00805" length="0.025"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
    <visual><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></visual>
    <collision><origin xyz="0 0 0.025" rpy="0 0 0"/><geometry><sphere radius="0.00805"/></geometry></collision>
  </link>
  <joint name="LFJ2" type="revolute">
    <parent link="lfproximal"/>
    <child link="lfmiddle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="lfdistal">
    <inertial><origin xyz="0 0 0.012" rpy="0 0 0"/><mass value="0.012"/><inertia ixx="1.643e-06" ixy="0" ixz="0" iyy="1.643e-06" iyz="0" izz="3.976e-07"/></inertial>
    <visual><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></visual>
    <collision><origin xyz="0 0 0.012" rpy="0 0 0"/><geometry><cylinder radius="0.00705" length="0.024"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
    <visual><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></visual>
    <collision><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><sphere radius="0.00705"/></geometry></collision>
  </link>
  <joint name="LFJ1" type="revolute">
    <parent link="lfmiddle"/>
    <child link="lfdistal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="lftip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="LFtip" type="fixed">
    <parent link="lfdistal"/>
    <child link="lftip"/>
    <origin xyz="0 0 0.026" rpy="0 0 0"/>
  </joint>
  <link name="thbase">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="THJ5" type="revolute">
    <parent link="palm"/>
    <child link="thbase"/>
    <origin xyz="0.034 -0.00858 0.029" rpy="0 0.785398 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.0472" upper="1.0472" effort="2" velocity="2"/>
  </joint>
  <link name="thproximal">
    <inertial><origin xyz="0 0 0.019" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="1.591e-05" ixy="0" ixz="0" iyy="1.591e-05" iyz="0" izz="4.507e-06"/></inertial>
    <visual><origin xyz="0 0 0.019" rpy="0 0 0"/><geometry><cylinder radius="0.013" length="0.038"/></geometry></visual>
    <collision><origin xyz="0 0 0.019" rpy="0 0 0"/><geometry><cylinder radius="0.013" length="0.038"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.013"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.013"/></geometry></collision>
    <visual><origin xyz="0 0 0.038" rpy="0 0 0"/><geometry><sphere radius="0.013"/></geometry></visual>
    <collision><origin xyz="0 0 0.038" rpy="0 0 0"/><geometry><sphere radius="0.013"/></geometry></collision>
  </link>
  <joint name="THJ4" type="revolute">
    <parent link="thbase"/>
    <child link="thproximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.2217" effort="2" velocity="2"/>
  </joint>
  <link name="thhub">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="THJ3" type="revolute">
    <parent link="thproximal"/>
    <child link="thhub"/>
    <origin xyz="0 0 0.038" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2094" upper="0.2094" effort="2" velocity="2"/>
  </joint>
  <link name="thmiddle">
    <inertial><origin xyz="0 0 0.016" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="5.667e-06" ixy="0" ixz="0" iyy="5.667e-06" iyz="0" izz="1.613e-06"/></inertial>
    <visual><origin xyz="0 0 0.016" rpy="0 0 0"/><geometry><cylinder radius="0.011" length="0.032"/></geometry></visual>
    <collision><origin xyz="0 0 0.016" rpy="0 0 0"/><geometry><cylinder radius="0.011" length="0.032"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.011"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.011"/></geometry></collision>
    <visual><origin xyz="0 0 0.032" rpy="0 0 0"/><geometry><sphere radius="0.011"/></geometry></visual>
    <collision><origin xyz="0 0 0.032" rpy="0 0 0"/><geometry><sphere radius="0.011"/></geometry></collision>
  </link>
  <joint name="THJ2" type="revolute">
    <parent link="thhub"/>
    <child link="thmiddle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6981" upper="0.6981" effort="2" velocity="2"/>
  </joint>
  <link name="thdistal">
    <inertial><origin xyz="0 0 0.013" rpy="0 0 0"/><mass value="0.016"/><inertia ixx="3.033e-06" ixy="0" ixz="0" iyy="3.033e-06" iyz="0" izz="9.028e-07"/></inertial>
    <visual><origin xyz="0 0 0.013" rpy="0 0 0"/><geometry><cylinder radius="0.00918" length="0.026"/></geometry></visual>
    <collision><origin xyz="0 0 0.013" rpy="0 0 0"/><geometry><cylinder radius="0.00918" length="0.026"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00918"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00918"/></geometry></collision>
    <visual><origin xyz="0 0 0.026" rpy="0 0 0"/><geometry><sphere radius="0.00918"/></geometry></visual>
    <collision><origin xyz="0 0 0.026" rpy="0 0 0"/><geometry><sphere radius="0.00918"/></geometry></collision>
  </link>
  <joint name="THJ1" type="revolute">
    <parent link="thmiddle"/>
    <child link="thdistal"/>
    <origin xyz="0 0 0.032" rpy="0 0 -1.5708"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2618" upper="1.5708" effort="2" velocity="2"/>
  </joint>
  <link name="thtip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>
  </link>
  <joint name="THtip" type="fixed">
    <parent link="thdistal"/>
    <child link="thtip"/>
    <origin xyz="0 0 0.0275" rpy="0 0 0"/>
  </joint>
</robot>
