<?xml version='1.0' encoding='ASCII'?>
<robot name="transfemoral_right">
  <link name="world"/>
  <link name="root_x_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0.0" ixz="0.0" iyy="1e-08" iyz="0.0" izz="1e-09"/>
    </inertial>
  </link>
  <link name="root_z_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0.0" ixz="0.0" iyy="1e-08" iyz="0.0" izz="1e-09"/>
    </inertial>
  </link>
  <link name="hat">
    <inertial>
      <origin xyz="0.0 0.0 0.3245184" rpy="0.0 -0.0 0.0"/>
      <mass value="50.85"/>
      <inertia ixx="3.3618961665884157" ixy="0.0" ixz="0.0" iyy="3.3618961665884157" iyz="0.0" izz="0.3361896166588416"/>
    </inertial>
    <visual name="hat_visual">
      <geometry>
        <box size="0.12 0.25 0.5184"/>
      </geometry>
      <origin xyz="0.0 0.0 0.2592" rpy="0.0 -0.0 0.0"/>
      <material name="hat_colour">
        <color rgba="0.55 0.6 0.7 1.0"/>
      </material>
    </visual>
  </link>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0.0 0.0 -0.190953" rpy="0.0 -0.0 0.0"/>
      <mass value="7.5"/>
      <inertia ixx="0.15217506186750002" ixy="0.0" ixz="0.0" iyy="0.15217506186750002" iyz="0.0" izz="0.015217506186750003"/>
    </inertial>
    <visual name="right_thigh_visual">
      <geometry>
        <box size="0.1 0.1 0.441"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.2205" rpy="0.0 -0.0 0.0"/>
      <material name="right_thigh_colour">
        <color rgba="0.85 0.35 0.25 1.0"/>
      </material>
    </visual>
  </link>
  <link name="right_shank">
    <inertial>
      <origin xyz="0.0 0.0 -0.09285000000000002" rpy="0.0 -0.0 0.0"/>
      <mass value="1.6"/>
      <inertia ixx="0.015349116000000003" ixy="0.0" ixz="0.0" iyy="0.015349116000000003" iyz="0.0" izz="0.0015349116000000003"/>
    </inertial>
    <visual name="right_shank_visual">
      <geometry>
        <box size="0.04 0.04 0.4428"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.2214" rpy="0.0 -0.0 0.0"/>
      <material name="right_shank_prosthesis">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="right_foot">
    <inertial>
      <origin xyz="0.0684 0.0 -0.0351" rpy="0.0 -0.0 0.0"/>
      <mass value="0.9"/>
      <inertia ixx="0.015200641439999999" ixy="0.0" ixz="0.0" iyy="0.015200641439999999" iyz="0.0" izz="0.001520064144"/>
    </inertial>
    <visual name="right_foot_visual">
      <geometry>
        <box size="0.2736 0.1 0.0702"/>
      </geometry>
      <origin xyz="0.0684 0.0 -0.0351" rpy="0.0 -0.0 0.0"/>
      <material name="right_foot_prosthesis">
        <color rgba="0.15 0.15 0.15 1.0"/>
      </material>
    </visual>
  </link>
  <link name="right_foot_contact_0"/>
  <link name="right_foot_contact_1"/>
  <link name="right_foot_contact_2"/>
  <link name="right_foot_contact_3"/>
  <link name="right_foot_contact_4"/>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0.0 0.0 -0.190953" rpy="0.0 -0.0 0.0"/>
      <mass value="7.5"/>
      <inertia ixx="0.15217506186750002" ixy="0.0" ixz="0.0" iyy="0.15217506186750002" iyz="0.0" izz="0.015217506186750003"/>
    </inertial>
    <visual name="left_thigh_visual">
      <geometry>
        <box size="0.1 0.1 0.441"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.2205" rpy="0.0 -0.0 0.0"/>
      <material name="left_thigh_colour">
        <color rgba="0.25 0.45 0.85 1.0"/>
      </material>
    </visual>
  </link>
  <link name="left_shank">
    <inertial>
      <origin xyz="0.0 0.0 -0.1917324" rpy="0.0 -0.0 0.0"/>
      <mass value="3.4875"/>
      <inertia ixx="0.062365344632567994" ixy="0.0" ixz="0.0" iyy="0.062365344632567994" iyz="0.0" izz="0.006236534463256799"/>
    </inertial>
    <visual name="left_shank_visual">
      <geometry>
        <box size="0.1 0.1 0.4428"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.2214" rpy="0.0 -0.0 0.0"/>
      <material name="left_shank_colour">
        <color rgba="0.25 0.45 0.85 1.0"/>
      </material>
    </visual>
  </link>
  <link name="left_foot">
    <inertial>
      <origin xyz="0.0684 0.0 -0.0351" rpy="0.0 -0.0 0.0"/>
      <mass value="1.0875000000000001"/>
      <inertia ixx="0.01836744174" ixy="0.0" ixz="0.0" iyy="0.01836744174" iyz="0.0" izz="0.0018367441740000001"/>
    </inertial>
    <visual name="left_foot_visual">
      <geometry>
        <box size="0.2736 0.1 0.0702"/>
      </geometry>
      <origin xyz="0.0684 0.0 -0.0351" rpy="0.0 -0.0 0.0"/>
      <material name="left_foot_colour">
        <color rgba="0.25 0.45 0.85 1.0"/>
      </material>
    </visual>
  </link>
  <link name="left_foot_contact_0"/>
  <link name="left_foot_contact_1"/>
  <link name="left_foot_contact_2"/>
  <link name="left_foot_contact_3"/>
  <link name="left_foot_contact_4"/>
  <link name="right_knee_damper_upper"/>
  <link name="right_knee_damper_lower"/>
  <link name="right_knee_crank_pin"/>
  <link name="right_knee_slider_rest"/>
  <link name="right_knee_spring_seat"/>
  <joint name="root_x" type="prismatic">
    <parent link="world"/>
    <child link="root_x_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="10000.0" velocity="100.0" lower="-1000.0" upper="1000.0"/>
  </joint>
  <joint name="root_z" type="prismatic">
    <parent link="root_x_link"/>
    <child link="root_z_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="10000.0" velocity="100.0" lower="-1000.0" upper="1000.0"/>
  </joint>
  <joint name="root_pitch" type="revolute">
    <parent link="root_z_link"/>
    <child link="hat"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="right_hip" type="revolute">
    <parent link="hat"/>
    <child link="right_thigh"/>
    <origin xyz="0.0 -0.08595 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0.0 0.0 -0.441" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="right_ankle" type="revolute">
    <parent link="right_shank"/>
    <child link="right_foot"/>
    <origin xyz="0.0 0.0 -0.4428" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="right_foot_contact_0_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_foot_contact_0"/>
    <origin xyz="-0.0684 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="right_foot_contact_1_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_foot_contact_1"/>
    <origin xyz="0.0 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="right_foot_contact_2_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_foot_contact_2"/>
    <origin xyz="0.0684 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="right_foot_contact_3_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_foot_contact_3"/>
    <origin xyz="0.13679999999999998 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="right_foot_contact_4_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_foot_contact_4"/>
    <origin xyz="0.2052 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="left_hip" type="revolute">
    <parent link="hat"/>
    <child link="left_thigh"/>
    <origin xyz="0.0 0.08595 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0.0 0.0 -0.441" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="left_ankle" type="revolute">
    <parent link="left_shank"/>
    <child link="left_foot"/>
    <origin xyz="0.0 0.0 -0.4428" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 -1.0 0.0"/>
    <limit effort="1000.0" velocity="100.0" lower="-3.141592653589793" upper="3.141592653589793"/>
  </joint>
  <joint name="left_foot_contact_0_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_foot_contact_0"/>
    <origin xyz="-0.0684 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="left_foot_contact_1_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_foot_contact_1"/>
    <origin xyz="0.0 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="left_foot_contact_2_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_foot_contact_2"/>
    <origin xyz="0.0684 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="left_foot_contact_3_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_foot_contact_3"/>
    <origin xyz="0.13679999999999998 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="left_foot_contact_4_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_foot_contact_4"/>
    <origin xyz="0.2052 0.0 -0.0702" rpy="0.0 -0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
  </joint>
  <joint name="right_knee_damper_upper_joint" type="fixed">
    <parent link="right_thigh"/>
    <child link="right_knee_damper_upper"/>
    <origin xyz="-0.031 0.0 -0.441" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="right_knee_damper_lower_joint" type="fixed">
    <parent link="right_shank"/>
    <child link="right_knee_damper_lower"/>
    <origin xyz="0.0 0.0 -0.21" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="right_knee_crank_pin_joint" type="fixed">
    <parent link="right_thigh"/>
    <child link="right_knee_crank_pin"/>
    <origin xyz="0.17726539554219745 0.0 -0.4722566719800475" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="right_knee_slider_rest_joint" type="fixed">
    <parent link="right_shank"/>
    <child link="right_knee_slider_rest"/>
    <origin xyz="0.04 0.0 -0.4069669475736811" rpy="0.0 -0.0 0.0"/>
  </joint>
  <joint name="right_knee_spring_seat_joint" type="fixed">
    <parent link="right_shank"/>
    <child link="right_knee_spring_seat"/>
    <origin xyz="0.04 0.0 -0.20696694757368111" rpy="0.0 -0.0 0.0"/>
  </joint>
</robot>
