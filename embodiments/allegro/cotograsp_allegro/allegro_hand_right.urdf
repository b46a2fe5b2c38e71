<?xml version="1.0"?>
<!-- Allegro Hand right (16 DoF), written for the CoToGrasp SDK from public kinematic facts; primitive collision geometry. See README.md for provenance. -->
<robot name="allegro_hand_right">
  <link name="palm_link">
    <inertial><origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/><mass value="0.4154"/><inertia ixx="0.0007544" ixy="0" ixz="0" iyy="0.00037" iyz="0" izz="0.0004996"/></inertial>
    <visual><origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/><geometry><box size="0.0408 0.113 0.095"/></geometry></visual>
    <collision><origin xyz="-0.0093 0 -0.0475" rpy="0 0 0"/><geometry><box size="0.0408 0.113 0.095"/></geometry></collision>
  </link>
  <link name="link_0.0">
    <inertial><origin xyz="0 0 0.0082" rpy="0 0 0"/><mass value="0.0119"/><inertia ixx="1.017e-06" ixy="0" ixz="0" iyy="6.477e-07" iyz="0" izz="1.131e-06"/></inertial>
    <visual><origin xyz="0 0 0.0082" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></visual>
    <collision><origin xyz="0 0 0.0082" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></collision>
  </link>
  <joint name="joint_0.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_0.0"/>
    <origin xyz="0 0.0435 -0.001542" rpy="-0.0872665 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="15" velocity="7"/>
  </joint>
  <link name="link_1.0">
    <inertial><origin xyz="0 0 0.027" rpy="0 0 0"/><mass value="0.065"/><inertia ixx="1.989e-05" ixy="0" ixz="0" iyy="1.788e-05" iyz="0" izz="6.177e-06"/></inertial>
    <visual><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></visual>
    <collision><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></collision>
  </link>
  <joint name="joint_1.0" type="revolute">
    <parent link="link_0.0"/>
    <child link="link_1.0"/>
    <origin xyz="0 0 0.0164" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="15" velocity="7"/>
  </joint>
  <link name="link_2.0">
    <inertial><origin xyz="0 0 0.0192" rpy="0 0 0"/><mass value="0.0355"/><inertia ixx="6.599e-06" ixy="0" ixz="0" iyy="5.499e-06" iyz="0" izz="3.374e-06"/></inertial>
    <visual><origin xyz="0 0 0.0192" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></visual>
    <collision><origin xyz="0 0 0.0192" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></collision>
  </link>
  <joint name="joint_2.0" type="revolute">
    <parent link="link_1.0"/>
    <child link="link_2.0"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="15" velocity="7"/>
  </joint>
  <link name="link_3.0">
    <inertial><origin xyz="0 0 0.01335" rpy="0 0 0"/><mass value="0.0096"/><inertia ixx="1.175e-06" ixy="0" ixz="0" iyy="8.776e-07" iyz="0" izz="9.123e-07"/></inertial>
    <visual><origin xyz="0 0 0.01335" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></visual>
    <collision><origin xyz="0 0 0.01335" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></collision>
  </link>
  <joint name="joint_3.0" type="revolute">
    <parent link="link_2.0"/>
    <child link="link_3.0"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="15" velocity="7"/>
  </joint>
  <link name="link_3.0_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0168"/><inertia ixx="1.613e-06" ixy="0" ixz="0" iyy="1.613e-06" iyz="0" izz="1.613e-06"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="joint_3.0_tip" type="fixed">
    <parent link="link_3.0"/>
    <child link="link_3.0_tip"/>
    <origin xyz="0 0 0.0267" rpy="0 0 0"/>
  </joint>
  <link name="link_4.0">
    <inertial><origin xyz="0 0 0.0082" rpy="0 0 0"/><mass value="0.0119"/><inertia ixx="1.017e-06" ixy="0" ixz="0" iyy="6.477e-07" iyz="0" izz="1.131e-06"/></inertial>
    <visual><origin xyz="0 0 0.0082" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></visual>
    <collision><origin xyz="0 0 0.0082" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></collision>
  </link>
  <joint name="joint_4.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_4.0"/>
    <origin xyz="0 0 0.0007" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="15" velocity="7"/>
  </joint>
  <link name="link_5.0">
    <inertial><origin xyz="0 0 0.027" rpy="0 0 0"/><mass value="0.065"/><inertia ixx="1.989e-05" ixy="0" ixz="0" iyy="1.788e-05" iyz="0" izz="6.177e-06"/></inertial>
    <visual><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></visual>
    <collision><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></collision>
  </link>
  <joint name="joint_5.0" type="revolute">
    <parent link="link_4.0"/>
    <child link="link_5.0"/>
    <origin xyz="0 0 0.0164" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="15" velocity="7"/>
  </joint>
  <link name="link_6.0">
    <inertial><origin xyz="0 0 0.0192" rpy="0 0 0"/><mass value="0.0355"/><inertia ixx="6.599e-06" ixy="0" ixz="0" iyy="5.499e-06" iyz="0" izz="3.374e-06"/></inertial>
    <visual><origin xyz="0 0 0.0192" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></visual>
    <collision><origin xyz="0 0 0.0192" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></collision>
  </link>
  <joint name="joint_6.0" type="revolute">
    <parent link="link_5.0"/>
    <child link="link_6.0"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="15" velocity="7"/>
  </joint>
  <link name="link_7.0">
    <inertial><origin xyz="0 0 0.01335" rpy="0 0 0"/><mass value="0.0096"/><inertia ixx="1.175e-06" ixy="0" ixz="0" iyy="8.776e-07" iyz="0" izz="9.123e-07"/></inertial>
    <visual><origin xyz="0 0 0.01335" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></visual>
    <collision><origin xyz="0 0 0.01335" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></collision>
  </link>
  <joint name="joint_7.0" type="revolute">
    <parent link="link_6.0"/>
    <child link="link_7.0"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="15" velocity="7"/>
  </joint>
  <link name="link_7.0_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0168"/><inertia ixx="1.613e-06" ixy="0" ixz="0" iyy="1.613e-06" iyz="0" izz="1.613e-06"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="joint_7.0_tip" type="fixed">
    <parent link="link_7.0"/>
    <child link="link_7.0_tip"/>
    <origin xyz="0 0 0.0267" rpy="0 0 0"/>
  </joint>
  <link name="link_8.0">
    <inertial><origin xyz="0 0 0.0082" rpy="0 0 0"/><mass value="0.0119"/><inertia ixx="1.017e-06" ixy="0" ixz="0" iyy="6.477e-07" iyz="0" izz="1.131e-06"/></inertial>
    <visual><origin xyz="0 0 0.0082" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></visual>
    <collision><origin xyz="0 0 0.0082" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0164"/></geometry></collision>
  </link>
  <joint name="joint_8.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_8.0"/>
    <origin xyz="0 -0.0435 -0.001542" rpy="0.0872665 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.47" upper="0.47" effort="15" velocity="7"/>
  </joint>
  <link name="link_9.0">
    <inertial><origin xyz="0 0 0.027" rpy="0 0 0"/><mass value="0.065"/><inertia ixx="1.989e-05" ixy="0" ixz="0" iyy="1.788e-05" iyz="0" izz="6.177e-06"/></inertial>
    <visual><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></visual>
    <collision><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.054"/></geometry></collision>
  </link>
  <joint name="joint_9.0" type="revolute">
    <parent link="link_8.0"/>
    <child link="link_9.0"/>
    <origin xyz="0 0 0.0164" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.196" upper="1.61" effort="15" velocity="7"/>
  </joint>
  <link name="link_10.0">
    <inertial><origin xyz="0 0 0.0192" rpy="0 0 0"/><mass value="0.0355"/><inertia ixx="6.599e-06" ixy="0" ixz="0" iyy="5.499e-06" iyz="0" izz="3.374e-06"/></inertial>
    <visual><origin xyz="0 0 0.0192" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></visual>
    <collision><origin xyz="0 0 0.0192" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0384"/></geometry></collision>
  </link>
  <joint name="joint_10.0" type="revolute">
    <parent link="link_9.0"/>
    <child link="link_10.0"/>
    <origin xyz="0 0 0.054" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.174" upper="1.709" effort="15" velocity="7"/>
  </joint>
  <link name="link_11.0">
    <inertial><origin xyz="0 0 0.01335" rpy="0 0 0"/><mass value="0.0096"/><inertia ixx="1.175e-06" ixy="0" ixz="0" iyy="8.776e-07" iyz="0" izz="9.123e-07"/></inertial>
    <visual><origin xyz="0 0 0.01335" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></visual>
    <collision><origin xyz="0 0 0.01335" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0267"/></geometry></collision>
  </link>
  <joint name="joint_11.0" type="revolute">
    <parent link="link_10.0"/>
    <child link="link_11.0"/>
    <origin xyz="0 0 0.0384" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.227" upper="1.618" effort="15" velocity="7"/>
  </joint>
  <link name="link_11.0_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0168"/><inertia ixx="1.613e-06" ixy="0" ixz="0" iyy="1.613e-06" iyz="0" izz="1.613e-06"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="joint_11.0_tip" type="fixed">
    <parent link="link_11.0"/>
    <child link="link_11.0_tip"/>
    <origin xyz="0 0 0.0267" rpy="0 0 0"/>
  </joint>
  <link name="link_12.0">
    <inertial><origin xyz="-0.0179 0.009 0.0145" rpy="0 0 0"/><mass value="0.0176"/><inertia ixx="4.732e-06" ixy="0" ixz="0" iyy="4.916e-06" iyz="0" izz="3.575e-06"/></inertial>
    <visual><origin xyz="-0.0179 0.009 0.0145" rpy="0 0 0"/><geometry><box size="0.0358 0.034 0.0455"/></geometry></visual>
    <collision><origin xyz="-0.0179 0.009 0.0145" rpy="0 0 0"/><geometry><box size="0.0358 0.034 0.0455"/></geometry></collision>
  </link>
  <joint name="joint_12.0" type="revolute">
    <parent link="palm_link"/>
    <child link="link_12.0"/>
    <origin xyz="-0.0182 0.019333 -0.045987" rpy="0 -1.65806 -1.5708"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0.263" upper="1.396" effort="15" velocity="7"/>
  </joint>
  <link name="link_13.0">
    <inertial><origin xyz="0 0 0.00885" rpy="0 0 0"/><mass value="0.0119"/><inertia ixx="1.061e-06" ixy="0" ixz="0" iyy="6.916e-07" iyz="0" izz="1.131e-06"/></inertial>
    <visual><origin xyz="0 0 0.00885" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0177"/></geometry></visual>
    <collision><origin xyz="0 0 0.00885" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0177"/></geometry></collision>
  </link>
  <joint name="joint_13.0" type="revolute">
    <parent link="link_12.0"/>
    <child link="link_13.0"/>
    <origin xyz="-0.027 0.005 0.0399" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.105" upper="1.163" effort="15" velocity="7"/>
  </joint>
  <link name="link_14.0">
    <inertial><origin xyz="0 0 0.0257" rpy="0 0 0"/><mass value="0.038"/><inertia ixx="1.076e-05" ixy="0" ixz="0" iyy="9.583e-06" iyz="0" izz="3.611e-06"/></inertial>
    <visual><origin xyz="0 0 0.0257" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0514"/></geometry></visual>
    <collision><origin xyz="0 0 0.0257" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0514"/></geometry></collision>
  </link>
  <joint name="joint_14.0" type="revolute">
    <parent link="link_13.0"/>
    <child link="link_14.0"/>
    <origin xyz="0 0 0.0177" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.189" upper="1.644" effort="15" velocity="7"/>
  </joint>
  <link name="link_15.0">
    <inertial><origin xyz="0 0 0.02115" rpy="0 0 0"/><mass value="0.0388"/><inertia ixx="8.231e-06" ixy="0" ixz="0" iyy="7.027e-06" iyz="0" izz="3.687e-06"/></inertial>
    <visual><origin xyz="0 0 0.02115" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0423"/></geometry></visual>
    <collision><origin xyz="0 0 0.02115" rpy="0 0 0"/><geometry><box size="0.0196 0.0275 0.0423"/></geometry></collision>
  </link>
  <joint name="joint_15.0" type="revolute">
    <parent link="link_14.0"/>
    <child link="link_15.0"/>
    <origin xyz="0 0 0.0514" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.162" upper="1.719" effort="15" velocity="7"/>
  </joint>
  <link name="link_15.0_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.0168"/><inertia ixx="1.613e-06" ixy="0" ixz="0" iyy="1.613e-06" iyz="0" izz="1.613e-06"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <joint name="joint_15.0_tip" type="fixed">
    <parent link="link_15.0"/>
    <child link="link_15.0_tip"/>
    <origin xyz="0 0 0.0423" rpy="0 0 0"/>
  </joint>
</robot>
