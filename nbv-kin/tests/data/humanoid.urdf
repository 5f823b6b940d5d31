<?xml version="1.0"?>
<!-- Test humanoid for nbv-kin: NAO-like dimensions (nao.md), 26 movable joints
     (one mimic: RHipYawPitch follows LHipYawPitch, so dof = 25), every joint kind:
     revolute, continuous (wrists), prismatic (fingers), fixed (camera, soles).
     Collision: sphere, box, cylinder, capsule. -->
<robot name="test_humanoid">
  <link name="torso">
    <inertial>
      <origin xyz="-0.00413 0 0.04342" rpy="0.1 -0.05 0.2"/>
      <mass value="1.04956"/>
      <inertia ixx="0.005" ixy="1e-05" ixz="-3e-05" iyy="0.0048" iyz="2e-06" izz="0.0032"/>
    </inertial>
    <collision>
      <origin xyz="0.0019 0 0.056" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.0642"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.01 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.01 0 -0.04" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.12 0.06"/>
      </geometry>
    </collision>
  </link>
  <link name="neck">
    <inertial>
      <origin xyz="-1e-05 0 -0.02742" rpy="0 0 0"/>
      <mass value="0.07842"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0.00109 0.00146 0.05719" rpy="0 0 0"/>
      <mass value="0.65973"/>
      <inertia ixx="0.0026" ixy="-5e-06" ixz="2e-05" iyy="0.0025" iyz="1e-06" izz="0.00085"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.053" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.053" length="0.141"/>
      </geometry>
    </collision>
  </link>
  <link name="camera">
  </link>
  <joint name="HeadYaw" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0 0 0.1265" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.08567" upper="2.08567" effort="10" velocity="8.26797"/>
  </joint>
  <joint name="HeadPitch" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.671952" upper="0.514872" effort="10" velocity="7.19407"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="head"/>
    <child link="camera"/>
    <origin xyz="0.05 0 0.11" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="LShoulder">
    <inertial>
      <origin xyz="-0.00165 -0.02663 0.00014" rpy="0 0 0"/>
      <mass value="0.09304"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="LBicep">
    <inertial>
      <origin xyz="0.02455 0.00563 0.0033" rpy="0 0 0"/>
      <mass value="0.15777"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <capsule radius="0.03" length="0.07"/>
      </geometry>
    </collision>
  </link>
  <link name="LElbow">
    <inertial>
      <origin xyz="-0.02744 0 -0.00014" rpy="0 0 0"/>
      <mass value="0.06483"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="LForeArm">
    <inertial>
      <origin xyz="0.02556 0.00281 0.00076" rpy="0 0 0"/>
      <mass value="0.07761"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <link name="LWrist">
    <inertial>
      <origin xyz="0.03434 -0.00088 0.00308" rpy="0 0 0"/>
      <mass value="0.18533"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
  </link>
  <link name="LFinger">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.02 0.01"/>
      </geometry>
    </collision>
  </link>
  <joint name="LShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="LShoulder"/>
    <origin xyz="0 0.098 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="10" velocity="8.26797"/>
  </joint>
  <joint name="LShoulderRoll" type="revolute">
    <parent link="LShoulder"/>
    <child link="LBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.314159" upper="1.32645" effort="10" velocity="7.19407"/>
  </joint>
  <joint name="LElbowYaw" type="revolute">
    <parent link="LBicep"/>
    <child link="LElbow"/>
    <origin xyz="0.105 0.015 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="10" velocity="8.26797"/>
  </joint>
  <joint name="LElbowRoll" type="revolute">
    <parent link="LElbow"/>
    <child link="LForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.54462" upper="-0.0349066" effort="10" velocity="7.19407"/>
  </joint>
  <joint name="LWristYaw" type="continuous">
    <parent link="LForeArm"/>
    <child link="LWrist"/>
    <origin xyz="0.05595 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="24.6229"/>
  </joint>
  <joint name="LHand" type="prismatic">
    <parent link="LWrist"/>
    <child link="LFinger"/>
    <origin xyz="0.05775 0 0.01231" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.02" effort="10" velocity="0.1"/>
  </joint>
  <link name="RShoulder">
    <inertial>
      <origin xyz="-0.00165 0.02663 0.00014" rpy="0 0 0"/>
      <mass value="0.09304"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="RBicep">
    <inertial>
      <origin xyz="0.02455 -0.00563 0.0033" rpy="0 0 0"/>
      <mass value="0.15777"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <capsule radius="0.03" length="0.07"/>
      </geometry>
    </collision>
  </link>
  <link name="RElbow">
    <inertial>
      <origin xyz="-0.02744 0 -0.00014" rpy="0 0 0"/>
      <mass value="0.06483"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="RForeArm">
    <inertial>
      <origin xyz="0.02556 -0.00281 0.00076" rpy="0 0 0"/>
      <mass value="0.07761"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.08"/>
      </geometry>
    </collision>
  </link>
  <link name="RWrist">
    <inertial>
      <origin xyz="0.03434 0.00088 0.00308" rpy="0 0 0"/>
      <mass value="0.18533"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
  </link>
  <link name="RFinger">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.02 0.01"/>
      </geometry>
    </collision>
  </link>
  <joint name="RShoulderPitch" type="revolute">
    <parent link="torso"/>
    <child link="RShoulder"/>
    <origin xyz="0 -0.098 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="10" velocity="8.26797"/>
  </joint>
  <joint name="RShoulderRoll" type="revolute">
    <parent link="RShoulder"/>
    <child link="RBicep"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.32645" upper="0.314159" effort="10" velocity="7.19407"/>
  </joint>
  <joint name="RElbowYaw" type="revolute">
    <parent link="RBicep"/>
    <child link="RElbow"/>
    <origin xyz="0.105 -0.015 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.08567" upper="2.08567" effort="10" velocity="8.26797"/>
  </joint>
  <joint name="RElbowRoll" type="revolute">
    <parent link="RElbow"/>
    <child link="RForeArm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0349066" upper="1.54462" effort="10" velocity="7.19407"/>
  </joint>
  <joint name="RWristYaw" type="continuous">
    <parent link="RForeArm"/>
    <child link="RWrist"/>
    <origin xyz="0.05595 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="24.6229"/>
  </joint>
  <joint name="RHand" type="prismatic">
    <parent link="RWrist"/>
    <child link="RFinger"/>
    <origin xyz="0.05775 0 0.01231" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.02" effort="10" velocity="0.1"/>
  </joint>
  <link name="LPelvis">
    <inertial>
      <origin xyz="-0.00781 -0.01114 0.02661" rpy="0 0 0"/>
      <mass value="0.06981"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="-0.0225 -0.0025 0.008" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
  </link>
  <link name="LHip">
    <inertial>
      <origin xyz="-0.01549 0.00029 -0.00515" rpy="0 0 0"/>
      <mass value="0.14053"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="LThigh">
    <inertial>
      <origin xyz="0.00138 0.00221 -0.05373" rpy="0 0 0"/>
      <mass value="0.38968"/>
      <inertia ixx="0.0016" ixy="1e-06" ixz="-1e-05" iyy="0.0016" iyz="2e-06" izz="0.0003"/>
    </inertial>
    <collision>
      <origin xyz="0 0.006 -0.0435" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.0022 0 -0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.1327"/>
      </geometry>
    </collision>
  </link>
  <link name="LTibia">
    <inertial>
      <origin xyz="0.00453 0.00225 -0.04936" rpy="0 0 0"/>
      <mass value="0.30142"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="-0.004 0 -0.0575" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.047" length="0.1404"/>
      </geometry>
    </collision>
  </link>
  <link name="LAnklePitch">
    <inertial>
      <origin xyz="0.00045 0.00029 0.00685" rpy="0 0 0"/>
      <mass value="0.13416"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.01 -0.005 0.01" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="LFoot">
    <inertial>
      <origin xyz="0.02542 0.0033 -0.03239" rpy="0 0 0"/>
      <mass value="0.17184"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.0315 0.006 -0.038" rpy="0 0 0"/>
      <geometry>
        <box size="0.157 0.088 0.015"/>
      </geometry>
    </collision>
  </link>
  <link name="LSole">
  </link>
  <joint name="LHipYawPitch" type="revolute">
    <parent link="torso"/>
    <child link="LPelvis"/>
    <origin xyz="0 0.05 -0.085" rpy="0 0 0"/>
    <axis xyz="0 0.7071067811865476 -0.7071067811865476"/>
    <limit lower="-1.14529" upper="0.740718" effort="10" velocity="4.16174"/>
  </joint>
  <joint name="LHipRoll" type="revolute">
    <parent link="LPelvis"/>
    <child link="LHip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.379435" upper="0.79046" effort="10" velocity="4.16174"/>
  </joint>
  <joint name="LHipPitch" type="revolute">
    <parent link="LHip"/>
    <child link="LThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.53589" upper="0.48398" effort="10" velocity="6.40239"/>
  </joint>
  <joint name="LKneePitch" type="revolute">
    <parent link="LThigh"/>
    <child link="LTibia"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.0923279" upper="2.11255" effort="10" velocity="6.40239"/>
  </joint>
  <joint name="LAnklePitch" type="revolute">
    <parent link="LTibia"/>
    <child link="LAnklePitch"/>
    <origin xyz="0 0 -0.1029" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.18944" upper="0.922581" effort="10" velocity="6.40239"/>
  </joint>
  <joint name="LAnkleRoll" type="revolute">
    <parent link="LAnklePitch"/>
    <child link="LFoot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.397761" upper="0.768992" effort="10" velocity="4.16174"/>
  </joint>
  <joint name="LSole_joint" type="fixed">
    <parent link="LFoot"/>
    <child link="LSole"/>
    <origin xyz="0 0 -0.04511" rpy="0 0 0"/>
  </joint>
  <link name="RPelvis">
    <inertial>
      <origin xyz="-0.00781 0.01114 0.02661" rpy="0 0 0"/>
      <mass value="0.06981"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="-0.0225 0.0025 0.008" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
    </collision>
  </link>
  <link name="RHip">
    <inertial>
      <origin xyz="-0.01549 -0.00029 -0.00515" rpy="0 0 0"/>
      <mass value="0.14053"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
  </link>
  <link name="RThigh">
    <inertial>
      <origin xyz="0.00138 -0.00221 -0.05373" rpy="0 0 0"/>
      <mass value="0.38968"/>
      <inertia ixx="0.0016" ixy="1e-06" ixz="-1e-05" iyy="0.0016" iyz="2e-06" izz="0.0003"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.006 -0.0435" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.0022 0 -0.04" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.1327"/>
      </geometry>
    </collision>
  </link>
  <link name="RTibia">
    <inertial>
      <origin xyz="0.00453 -0.00225 -0.04936" rpy="0 0 0"/>
      <mass value="0.30142"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="-0.004 0 -0.0575" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.047" length="0.1404"/>
      </geometry>
    </collision>
  </link>
  <link name="RAnklePitch">
    <inertial>
      <origin xyz="0.00045 -0.00029 0.00685" rpy="0 0 0"/>
      <mass value="0.13416"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.01 0.005 0.01" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
    </collision>
  </link>
  <link name="RFoot">
    <inertial>
      <origin xyz="0.02542 -0.0033 -0.03239" rpy="0 0 0"/>
      <mass value="0.17184"/>
      <inertia ixx="0.0001" ixy="1e-06" ixz="-2e-06" iyy="0.0001" iyz="3e-06" izz="0.0001"/>
    </inertial>
    <collision>
      <origin xyz="0.0315 -0.006 -0.038" rpy="0 0 0"/>
      <geometry>
        <box size="0.157 0.088 0.015"/>
      </geometry>
    </collision>
  </link>
  <link name="RSole">
  </link>
  <joint name="RHipYawPitch" type="revolute">
    <parent link="torso"/>
    <child link="RPelvis"/>
    <origin xyz="0 -0.05 -0.085" rpy="0 0 0"/>
    <axis xyz="0 0.7071067811865476 0.7071067811865476"/>
    <limit lower="-1.14529" upper="0.740718" effort="10" velocity="4.16174"/>
    <mimic joint="LHipYawPitch" multiplier="1.0" offset="0.0"/>
  </joint>
  <joint name="RHipRoll" type="revolute">
    <parent link="RPelvis"/>
    <child link="RHip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.79046" upper="0.379435" effort="10" velocity="4.16174"/>
  </joint>
  <joint name="RHipPitch" type="revolute">
    <parent link="RHip"/>
    <child link="RThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.53589" upper="0.48398" effort="10" velocity="6.40239"/>
  </joint>
  <joint name="RKneePitch" type="revolute">
    <parent link="RThigh"/>
    <child link="RTibia"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.0923279" upper="2.11255" effort="10" velocity="6.40239"/>
  </joint>
  <joint name="RAnklePitch" type="revolute">
    <parent link="RTibia"/>
    <child link="RAnklePitch"/>
    <origin xyz="0 0 -0.1029" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.1863" upper="0.932006" effort="10" velocity="6.40239"/>
  </joint>
  <joint name="RAnkleRoll" type="revolute">
    <parent link="RAnklePitch"/>
    <child link="RFoot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.768992" upper="0.397761" effort="10" velocity="4.16174"/>
  </joint>
  <joint name="RSole_joint" type="fixed">
    <parent link="RFoot"/>
    <child link="RSole"/>
    <origin xyz="0 0 -0.04511" rpy="0 0 0"/>
  </joint>
</robot>
