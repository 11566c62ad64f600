<?xml version="1.0"?>
<!-- Fujitsu HOAP-3 humanoid, 26 revolute joints.
     Kinematics, limits and mass properties from the Fujitsu HOAP-3 manual and
     mass-property sheet (3.26 kg chest: CPU, WLAN and battery).
     x forward, y left, z up; every link frame is parallel to WAIST at q = 0.
     Effort = peak allowable torque of the motor type; velocity = 4.76 rad/s,
     the highest velocity-limit setting of the joint boards.
     Geometry: simple primitives for display and contact. -->
<robot name="hoap3">
  <material name="grey"><color rgba="0.7 0.7 0.75 1"/></material>
  <link name="WAIST">
    <inertial>
      <origin xyz="-0.0322707 0.000329172 0.0111375" rpy="0 0 0"/>
      <mass value="0.417"/>
      <inertia ixx="6.6078e-04" iyy="1.7018e-04" izz="6.4212e-04" ixy="-4.9344e-06" ixz="6.7465e-06" iyz="1.5178e-06"/>
    </inertial>
    <visual name="WAIST_geom0">
      <origin xyz="-0.035 0 -0.02" rpy="0 0 0"/>
      <geometry>
        <box size="0.07 0.11 0.045"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="WAIST_geom0">
      <origin xyz="-0.035 0 -0.02" rpy="0 0 0"/>
      <geometry>
        <box size="0.07 0.11 0.045"/>
      </geometry>
    </collision>
  </link>
  <link name="CHEST">
    <inertial>
      <origin xyz="-0.049489 0.000892912 0.0841741" rpy="0 0 0"/>
      <mass value="3.26"/>
      <inertia ixx="1.2195e-02" iyy="1.7564e-02" izz="1.5671e-02" ixy="2.9548e-04" ixz="6.8400e-04" iyz="1.4579e-04"/>
    </inertial>
    <visual name="CHEST_geom0">
      <origin xyz="-0.05 0 0.0725" rpy="0 0 0"/>
      <geometry>
        <box size="0.12 0.16 0.135"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="CHEST_geom0">
      <origin xyz="-0.05 0 0.0725" rpy="0 0 0"/>
      <geometry>
        <box size="0.12 0.16 0.135"/>
      </geometry>
    </collision>
  </link>
  <link name="H_PAN">
    <inertial>
      <origin xyz="0.00539731 -0.00158067 0.0564034" rpy="0 0 0"/>
      <mass value="0.071"/>
      <inertia ixx="6.9057e-05" iyy="6.4124e-05" izz="3.3354e-05" ixy="1.0855e-06" ixz="-9.8369e-06" iyz="5.0894e-06"/>
    </inertial>
    <visual name="H_PAN_geom0">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.015" length="0.06"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="H_PAN_geom0">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.015" length="0.06"/>
      </geometry>
    </collision>
  </link>
  <link name="H_TILT">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="H_ROLL">
    <inertial>
      <origin xyz="-0.00103952 1.82267e-05 0.00517985" rpy="0 0 0"/>
      <mass value="0.412"/>
      <inertia ixx="5.5236e-04" iyy="6.8213e-04" izz="7.3214e-04" ixy="3.1787e-06" ixz="-7.7732e-06" iyz="-4.5778e-07"/>
    </inertial>
    <visual name="H_ROLL_geom0">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry>
        <box size="0.11 0.1 0.085"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="H_ROLL_geom0">
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry>
        <box size="0.11 0.1 0.085"/>
      </geometry>
    </collision>
  </link>
  <link name="R_SFE">
    <inertial>
      <origin xyz="8.28367e-05 0.00634824 -0.00666808" rpy="0 0 0"/>
      <mass value="0.21"/>
      <inertia ixx="8.6669e-05" iyy="7.2962e-05" izz="6.6996e-05" ixy="-5.2114e-07" ixz="-6.5852e-08" iyz="-3.2496e-06"/>
    </inertial>
    <visual name="R_SFE_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.03 0.04"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_SFE_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.03 0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="R_SAA">
    <inertial>
      <origin xyz="0.0463848 -0.00065756 -0.00377395" rpy="0 0 0"/>
      <mass value="0.234"/>
      <inertia ixx="9.5565e-05" iyy="1.9021e-04" izz="1.6691e-04" ixy="-4.3800e-06" ixz="-1.0948e-05" iyz="-1.9110e-07"/>
    </inertial>
    <visual name="R_SAA_geom0">
      <origin xyz="0.055 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.08"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_SAA_geom0">
      <origin xyz="0.055 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <link name="R_SHR">
    <inertial>
      <origin xyz="-0.00220452 0.00160245 -0.00272189" rpy="0 0 0"/>
      <mass value="0.1965"/>
      <inertia ixx="6.8066e-05" iyy="5.2914e-05" izz="6.4997e-05" ixy="-6.0200e-07" ixz="1.2129e-06" iyz="1.2116e-07"/>
    </inertial>
  </link>
  <link name="R_EB">
    <inertial>
      <origin xyz="0.0664225 -0.000615512 0.00100237" rpy="0 0 0"/>
      <mass value="0.216"/>
      <inertia ixx="1.0338e-04" iyy="3.3660e-04" izz="3.6057e-04" ixy="2.2050e-05" ixz="-4.5324e-07" iyz="8.9511e-07"/>
    </inertial>
    <visual name="R_EB_geom0">
      <origin xyz="0.024 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.018" length="0.04"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_EB_geom0">
      <origin xyz="0.024 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.018" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="R_WR">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="R_WR_geom0">
      <origin xyz="0.0625 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.105 0.03 0.05"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_WR_geom0">
      <origin xyz="0.0625 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.105 0.03 0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="L_SFE">
    <inertial>
      <origin xyz="-3.64197e-05 -0.00634825 -0.00664174" rpy="0 0 0"/>
      <mass value="0.21"/>
      <inertia ixx="8.6676e-05" iyy="7.2971e-05" izz="6.6998e-05" ixy="2.1365e-07" ixz="-8.5433e-08" iyz="3.1487e-06"/>
    </inertial>
    <visual name="L_SFE_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.03 0.04"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_SFE_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.03 0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="L_SAA">
    <inertial>
      <origin xyz="0.0463619 0.000747218 -0.00377403" rpy="0 0 0"/>
      <mass value="0.234"/>
      <inertia ixx="9.5535e-05" iyy="1.9070e-04" izz="1.6738e-04" ixy="4.5387e-06" ixz="-1.0820e-05" iyz="4.7274e-07"/>
    </inertial>
    <visual name="L_SAA_geom0">
      <origin xyz="0.055 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.08"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_SAA_geom0">
      <origin xyz="0.055 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <link name="L_SHR">
    <inertial>
      <origin xyz="-0.00209019 -0.00160227 -0.00270991" rpy="0 0 0"/>
      <mass value="0.1965"/>
      <inertia ixx="6.8105e-05" iyy="5.3043e-05" izz="6.5109e-05" ixy="5.6632e-07" ixz="1.6632e-06" iyz="-1.2495e-07"/>
    </inertial>
  </link>
  <link name="L_EB">
    <inertial>
      <origin xyz="0.0664766 0.000558629 0.000962091" rpy="0 0 0"/>
      <mass value="0.216"/>
      <inertia ixx="1.0330e-04" iyy="3.3523e-04" izz="3.5907e-04" ixy="-2.2230e-05" ixz="-7.3496e-07" iyz="-7.2663e-07"/>
    </inertial>
    <visual name="L_EB_geom0">
      <origin xyz="0.024 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.018" length="0.04"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_EB_geom0">
      <origin xyz="0.024 0 0" rpy="0 1.5707963267949 0"/>
      <geometry>
        <cylinder radius="0.018" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <link name="L_WR">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual name="L_WR_geom0">
      <origin xyz="0.0625 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.105 0.03 0.05"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_WR_geom0">
      <origin xyz="0.0625 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.105 0.03 0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="R_LR">
    <inertial>
      <origin xyz="0.0022399 -0.003015 0.0335846" rpy="0 0 0"/>
      <mass value="0.0587"/>
      <inertia ixx="4.3205e-05" iyy="5.9825e-05" izz="2.9576e-05" ixy="-4.0769e-07" ixz="2.9376e-06" iyz="5.7046e-06"/>
    </inertial>
  </link>
  <link name="R_LAA">
    <inertial>
      <origin xyz="0.0023778 -0.00113482 -0.00272697" rpy="0 0 0"/>
      <mass value="0.21"/>
      <inertia ixx="5.4736e-05" iyy="5.8710e-05" izz="6.9414e-05" ixy="-5.1388e-07" ixz="4.5001e-07" iyz="8.9360e-07"/>
    </inertial>
    <visual name="R_LAA_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.045 0.04 0.03"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_LAA_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.045 0.04 0.03"/>
      </geometry>
    </collision>
  </link>
  <link name="R_LFE">
    <inertial>
      <origin xyz="0.00616508 -0.00326392 -0.0698208" rpy="0 0 0"/>
      <mass value="0.519"/>
      <inertia ixx="7.1543e-04" iyy="6.6966e-04" izz="3.3344e-04" ixy="-1.8533e-05" ixz="-1.0466e-05" iyz="2.8618e-05"/>
    </inertial>
    <visual name="R_LFE_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.065"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_LFE_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <link name="R_KN">
    <inertial>
      <origin xyz="0.00536785 -0.0046975 -0.0508521" rpy="0 0 0"/>
      <mass value="0.328"/>
      <inertia ixx="3.3474e-04" iyy="2.7348e-04" izz="2.1400e-04" ixy="-9.4817e-06" ixz="-2.6305e-05" iyz="-1.5271e-05"/>
    </inertial>
    <visual name="R_KN_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.024" length="0.065"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_KN_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.024" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <link name="R_AFE">
    <inertial>
      <origin xyz="0.00366853 -0.00133746 0.00293669" rpy="0 0 0"/>
      <mass value="0.195"/>
      <inertia ixx="5.2975e-05" iyy="5.2791e-05" izz="6.3546e-05" ixy="-9.5491e-07" ixz="2.9698e-07" iyz="-5.8574e-07"/>
    </inertial>
  </link>
  <link name="R_AAA">
    <inertial>
      <origin xyz="0.00827642 -0.00324167 -0.0292236" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="8.2035e-05" iyy="1.7831e-04" izz="2.1926e-04" ixy="3.4799e-06" ixz="1.6341e-05" iyz="-3.3018e-06"/>
    </inertial>
    <visual name="R_AAA_geom0">
      <origin xyz="0.005 0 -0.022" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.045 0.022"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_AAA_geom0">
      <origin xyz="0.005 0 -0.022" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.045 0.022"/>
      </geometry>
    </collision>
    <visual name="R_SOLE_geom">
      <origin xyz="0.014 -0.005 -0.0375" rpy="0 0 0"/>
      <geometry>
        <box size="0.108 0.073 0.005"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="R_SOLE_geom">
      <origin xyz="0.014 -0.005 -0.0375" rpy="0 0 0"/>
      <geometry>
        <box size="0.108 0.073 0.005"/>
      </geometry>
    </collision>
  </link>
  <link name="L_LR">
    <inertial>
      <origin xyz="0.00225088 0.00300449 0.0335846" rpy="0 0 0"/>
      <mass value="0.0587"/>
      <inertia ixx="4.3208e-05" iyy="5.9822e-05" izz="2.9577e-05" ixy="3.8591e-07" ixz="2.9115e-06" iyz="-5.7159e-06"/>
    </inertial>
  </link>
  <link name="L_LAA">
    <inertial>
      <origin xyz="0.00238665 0.00124723 -0.00271179" rpy="0 0 0"/>
      <mass value="0.21"/>
      <inertia ixx="5.4556e-05" iyy="5.8570e-05" izz="6.9324e-05" ixy="6.1833e-07" ixz="4.4311e-07" iyz="-5.1197e-07"/>
    </inertial>
    <visual name="L_LAA_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.045 0.04 0.03"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_LAA_geom0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.045 0.04 0.03"/>
      </geometry>
    </collision>
  </link>
  <link name="L_LFE">
    <inertial>
      <origin xyz="0.00627642 0.00331502 -0.0699224" rpy="0 0 0"/>
      <mass value="0.519"/>
      <inertia ixx="7.1436e-04" iyy="6.6904e-04" izz="3.3312e-04" ixy="2.1129e-05" ixz="-1.0430e-05" iyz="-2.9347e-05"/>
    </inertial>
    <visual name="L_LFE_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.065"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_LFE_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.025" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <link name="L_KN">
    <inertial>
      <origin xyz="0.00537031 0.00487773 -0.0508386" rpy="0 0 0"/>
      <mass value="0.328"/>
      <inertia ixx="3.3177e-04" iyy="2.7352e-04" izz="2.1099e-04" ixy="8.6072e-06" ixz="-2.6283e-05" iyz="1.5836e-05"/>
    </inertial>
    <visual name="L_KN_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.024" length="0.065"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_KN_geom0">
      <origin xyz="0 0 -0.0525" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.024" length="0.065"/>
      </geometry>
    </collision>
  </link>
  <link name="L_AFE">
    <inertial>
      <origin xyz="0.00369219 0.00119731 0.00292057" rpy="0 0 0"/>
      <mass value="0.195"/>
      <inertia ixx="5.3146e-05" iyy="5.2690e-05" izz="6.3554e-05" ixy="8.9246e-07" ixz="2.6759e-07" iyz="8.6738e-07"/>
    </inertial>
  </link>
  <link name="L_AAA">
    <inertial>
      <origin xyz="0.00827642 0.0033462 -0.0292236" rpy="0 0 0"/>
      <mass value="0.154"/>
      <inertia ixx="8.1929e-05" iyy="1.7831e-04" izz="2.1916e-04" ixy="-2.8469e-06" ixz="1.6341e-05" iyz="2.7221e-06"/>
    </inertial>
    <visual name="L_AAA_geom0">
      <origin xyz="0.005 0 -0.022" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.045 0.022"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_AAA_geom0">
      <origin xyz="0.005 0 -0.022" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.045 0.022"/>
      </geometry>
    </collision>
    <visual name="L_SOLE_geom">
      <origin xyz="0.014 0.005 -0.0375" rpy="0 0 0"/>
      <geometry>
        <box size="0.108 0.073 0.005"/>
      </geometry>
        <material name="grey"/>
    </visual>
    <collision name="L_SOLE_geom">
      <origin xyz="0.014 0.005 -0.0375" rpy="0 0 0"/>
      <geometry>
        <box size="0.108 0.073 0.005"/>
      </geometry>
    </collision>
  </link>
  <joint name="WAIST_CHEST_joint" type="revolute">
    <parent link="WAIST"/>
    <child link="CHEST"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.610865" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="CHEST_H_PAN_joint" type="revolute">
    <parent link="CHEST"/>
    <child link="H_PAN"/>
    <origin xyz="-0.035 0 0.125" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.047198" upper="1.047198" effort="1.12" velocity="4.76"/>
  </joint>
  <joint name="H_PAN_H_TILT_joint" type="revolute">
    <parent link="H_PAN"/>
    <child link="H_TILT"/>
    <origin xyz="0.015 0 0.103" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398" upper="0.261799" effort="1.12" velocity="4.76"/>
  </joint>
  <joint name="H_TILT_H_ROLL_joint" type="revolute">
    <parent link="H_TILT"/>
    <child link="H_ROLL"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.261799" upper="0.261799" effort="1.12" velocity="4.76"/>
  </joint>
  <joint name="CHEST_R_SFE_joint" type="revolute">
    <parent link="CHEST"/>
    <child link="R_SFE"/>
    <origin xyz="-0.035 -0.111 0.125" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="2.443461" effort="3" velocity="4.76"/>
  </joint>
  <joint name="R_SFE_R_SAA_joint" type="revolute">
    <parent link="R_SFE"/>
    <child link="R_SAA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.570796" upper="0" effort="3" velocity="4.76"/>
  </joint>
  <joint name="R_SAA_R_SHR_joint" type="revolute">
    <parent link="R_SAA"/>
    <child link="R_SHR"/>
    <origin xyz="0.111 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796" upper="1.570796" effort="3" velocity="4.76"/>
  </joint>
  <joint name="R_SHR_R_EB_joint" type="revolute">
    <parent link="R_SHR"/>
    <child link="R_EB"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.007129" upper="0" effort="3" velocity="4.76"/>
  </joint>
  <joint name="R_EB_R_WR_joint" type="revolute">
    <parent link="R_EB"/>
    <child link="R_WR"/>
    <origin xyz="0.0478 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="0.36" velocity="4.76"/>
  </joint>
  <joint name="CHEST_L_SFE_joint" type="revolute">
    <parent link="CHEST"/>
    <child link="L_SFE"/>
    <origin xyz="-0.035 0.111 0.125" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="2.443461" effort="3" velocity="4.76"/>
  </joint>
  <joint name="L_SFE_L_SAA_joint" type="revolute">
    <parent link="L_SFE"/>
    <child link="L_SAA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.570796" effort="3" velocity="4.76"/>
  </joint>
  <joint name="L_SAA_L_SHR_joint" type="revolute">
    <parent link="L_SAA"/>
    <child link="L_SHR"/>
    <origin xyz="0.111 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.588250" upper="1.588250" effort="3" velocity="4.76"/>
  </joint>
  <joint name="L_SHR_L_EB_joint" type="revolute">
    <parent link="L_SHR"/>
    <child link="L_EB"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.007129" upper="0" effort="3" velocity="4.76"/>
  </joint>
  <joint name="L_EB_L_WR_joint" type="revolute">
    <parent link="L_EB"/>
    <child link="L_WR"/>
    <origin xyz="0.0478 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796" upper="1.570796" effort="0.36" velocity="4.76"/>
  </joint>
  <joint name="WAIST_R_LR_joint" type="revolute">
    <parent link="WAIST"/>
    <child link="R_LR"/>
    <origin xyz="-0.035 -0.039 -0.055" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.570796" upper="0.523599" effort="3" velocity="4.76"/>
  </joint>
  <joint name="R_LR_R_LAA_joint" type="revolute">
    <parent link="R_LR"/>
    <child link="R_LAA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.523599" upper="0.349066" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="R_LAA_R_LFE_joint" type="revolute">
    <parent link="R_LAA"/>
    <child link="R_LFE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.396263" upper="1.221730" effort="3" velocity="4.76"/>
  </joint>
  <joint name="R_LFE_R_KN_joint" type="revolute">
    <parent link="R_LFE"/>
    <child link="R_KN"/>
    <origin xyz="0 0 -0.105" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.087266" upper="2.268928" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="R_KN_R_AFE_joint" type="revolute">
    <parent link="R_KN"/>
    <child link="R_AFE"/>
    <origin xyz="0 0 -0.105" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="R_AFE_R_AAA_joint" type="revolute">
    <parent link="R_AFE"/>
    <child link="R_AAA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.436332" upper="0.436332" effort="3" velocity="4.76"/>
  </joint>
  <joint name="WAIST_L_LR_joint" type="revolute">
    <parent link="WAIST"/>
    <child link="L_LR"/>
    <origin xyz="-0.035 0.039 -0.055" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523599" upper="1.570796" effort="3" velocity="4.76"/>
  </joint>
  <joint name="L_LR_L_LAA_joint" type="revolute">
    <parent link="L_LR"/>
    <child link="L_LAA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.349066" upper="0.523599" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="L_LAA_L_LFE_joint" type="revolute">
    <parent link="L_LAA"/>
    <child link="L_LFE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.396263" upper="1.221730" effort="3" velocity="4.76"/>
  </joint>
  <joint name="L_LFE_L_KN_joint" type="revolute">
    <parent link="L_LFE"/>
    <child link="L_KN"/>
    <origin xyz="0 0 -0.105" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.087266" upper="2.268928" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="L_KN_L_AFE_joint" type="revolute">
    <parent link="L_KN"/>
    <child link="L_AFE"/>
    <origin xyz="0 0 -0.105" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="4.5" velocity="4.76"/>
  </joint>
  <joint name="L_AFE_L_AAA_joint" type="revolute">
    <parent link="L_AFE"/>
    <child link="L_AAA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.436332" upper="0.436332" effort="3" velocity="4.76"/>
  </joint>
  <link name="HEAD"/>
  <joint name="H_ROLL_HEAD_fixed" type="fixed">
    <parent link="H_ROLL"/>
    <child link="HEAD"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
  </joint>
  <link name="EYE"/>
  <joint name="H_ROLL_EYE_fixed" type="fixed">
    <parent link="H_ROLL"/>
    <child link="EYE"/>
    <origin xyz="0.06 0 -0.004" rpy="0 0 0"/>
  </joint>
  <link name="REYE"/>
  <joint name="H_ROLL_REYE_fixed" type="fixed">
    <parent link="H_ROLL"/>
    <child link="REYE"/>
    <origin xyz="0.05 -0.03 -0.004" rpy="0 0 0"/>
  </joint>
  <link name="LEYE"/>
  <joint name="H_ROLL_LEYE_fixed" type="fixed">
    <parent link="H_ROLL"/>
    <child link="LEYE"/>
    <origin xyz="0.05 0.03 -0.004" rpy="0 0 0"/>
  </joint>
  <link name="R_HAND">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="R_WR_R_HAND_fixed" type="fixed">
    <parent link="R_WR"/>
    <child link="R_HAND"/>
    <origin xyz="0.055 0 0" rpy="0 0 0"/>
  </joint>
  <link name="L_HAND">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="L_WR_L_HAND_fixed" type="fixed">
    <parent link="L_WR"/>
    <child link="L_HAND"/>
    <origin xyz="0.055 0 0" rpy="0 0 0"/>
  </joint>
  <link name="R_FOOT"/>
  <joint name="R_AAA_R_FOOT_fixed" type="fixed">
    <parent link="R_AAA"/>
    <child link="R_FOOT"/>
    <origin xyz="0.014 -0.005 -0.04" rpy="0 0 0"/>
  </joint>
  <link name="L_FOOT"/>
  <joint name="L_AAA_L_FOOT_fixed" type="fixed">
    <parent link="L_AAA"/>
    <child link="L_FOOT"/>
    <origin xyz="0.014 0.005 -0.04" rpy="0 0 0"/>
  </joint>
  <link name="R_SOLE_ANKLE"/>
  <joint name="R_AAA_R_SOLE_ANKLE_fixed" type="fixed">
    <parent link="R_AAA"/>
    <child link="R_SOLE_ANKLE"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
  <link name="L_SOLE_ANKLE"/>
  <joint name="L_AAA_L_SOLE_ANKLE_fixed" type="fixed">
    <parent link="L_AAA"/>
    <child link="L_SOLE_ANKLE"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
  <link name="R_GRIP"/>
  <joint name="R_EB_R_GRIP_fixed" type="fixed">
    <parent link="R_EB"/>
    <child link="R_GRIP"/>
    <origin xyz="0.133 0 0" rpy="0 0 0"/>
  </joint>
  <link name="L_GRIP"/>
  <joint name="L_EB_L_GRIP_fixed" type="fixed">
    <parent link="L_EB"/>
    <child link="L_GRIP"/>
    <origin xyz="0.133 0 0" rpy="0 0 0"/>
  </joint>
  <link name="R_HAND_TIP"/>
  <joint name="R_EB_R_HAND_TIP_fixed" type="fixed">
    <parent link="R_EB"/>
    <child link="R_HAND_TIP"/>
    <origin xyz="0.171 0 0" rpy="0 0 0"/>
  </joint>
  <link name="L_HAND_TIP"/>
  <joint name="L_EB_L_HAND_TIP_fixed" type="fixed">
    <parent link="L_EB"/>
    <child link="L_HAND_TIP"/>
    <origin xyz="0.171 0 0" rpy="0 0 0"/>
  </joint>
  <link name="IMU"/>
  <joint name="CHEST_IMU_fixed" type="fixed">
    <parent link="CHEST"/>
    <child link="IMU"/>
    <origin xyz="-0.035 0 0.07" rpy="0 0 0"/>
  </joint>
</robot>
