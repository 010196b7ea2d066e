<?xml version="1.0" encoding="utf-8"?>
<!-- Derived from example-robot-data panda.urdf by make_reference.py: joints panda_finger_joint1, panda_finger_joint2 turned into fixed joints (== locked at q=0). -->
<robot name="panda">
    <link name="panda_link0">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link0.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link0.stl" />
            </geometry>
        </collision>
        <inertial>
            <origin rpy="0 0 0" xyz="-0.041018 -0.00014 0.049974" />
            <mass value="0.629769" />
            <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285" />
        </inertial>
    </link>
    <link name="panda_link1">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link1.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link1.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="0.0026355478288438393 -0.004334081129547798 -0.03729993128665117" rpy="0 0 0"/>
        <mass value="4.965060596863685"/>
        <inertia ixx="0.5342367900486527" ixy="-0.00014629066680741775" ixz="0.005130605641957605" iyy="0.5334651293570166" iyz="0.01443699600621562" izz="0.008138759615520783"/>
      </inertial>
    </link>
    <joint name="panda_joint1" type="revolute">
        <origin rpy="0 0 0" xyz="0 0 0.333" />
        <parent link="panda_link0" />
        <child link="panda_link1" />
        <axis xyz="0 0 1" />
        <limit effort="87.0" lower="-2.8973" upper="2.8973" velocity="2.175" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <dynamics damping="2.729059832947084" friction="3.916820831953341"/>
    </joint>
    <link name="panda_link2">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link2.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link2.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="0.0016644974628533238 -0.019247426630042513 0.011679636813144377" rpy="0 0 0"/>
        <mass value="0.6544094762589991"/>
        <inertia ixx="0.009442641064239508" ixy="-0.004592331143513433" ixz="0.012034096078008654" iyy="0.03345992597378742" iyz="0.0009960560785434482" izz="0.03067214892048878"/>
      </inertial>
    </link>
    <joint name="panda_joint2" type="revolute">
        <origin rpy="-1.5707963267948966 0 0" xyz="0 0 0" />
        <parent link="panda_link1" />
        <child link="panda_link2" />
        <axis xyz="0 0 1" />
        <limit effort="87.0" lower="-1.7628" upper="1.7628" velocity="2.175" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-1.7628" soft_upper_limit="1.7628" />
        <dynamics damping="2.7651336322626174" friction="2.9900841576317414"/>
    </joint>
    <link name="panda_link3">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link3.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link3.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="0.013454178712240958 0.02753662048992779 -0.077131521040292" rpy="0 0 0"/>
        <mass value="3.815685494196862"/>
        <inertia ixx="0.0475800075004807" ixy="-0.006196403671885764" ixz="-0.014718427228734978" iyy="0.046484141151507695" iyz="-0.016671422584049692" izz="0.013470196508800776"/>
      </inertial>
    </link>
    <joint name="panda_joint3" type="revolute">
        <origin rpy="1.5707963267948966 0 0" xyz="0 -0.316 0" />
        <parent link="panda_link2" />
        <child link="panda_link3" />
        <axis xyz="0 0 1" />
        <limit effort="87.0" lower="-2.8973" upper="2.8973" velocity="2.175" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <dynamics damping="1.8249405554412477" friction="1.0979471549206694"/>
    </joint>
    <link name="panda_link4">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link4.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link4.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="-0.05392819775780769 0.11307694180806897 0.04478740800359904" rpy="0 0 0"/>
        <mass value="2.95331828731445"/>
        <inertia ixx="0.02889248133832658" ixy="0.007086183776268608" ixz="-0.0032443851255390035" iyy="0.0207576797904613" iyz="0.006956353586256167" izz="0.02965347969252878"/>
      </inertial>
    </link>
    <joint name="panda_joint4" type="revolute">
        <origin rpy="1.5707963267948966 0 0" xyz="0.0825 0 0" />
        <parent link="panda_link3" />
        <child link="panda_link4" />
        <axis xyz="0 0 1" />
        <limit effort="87.0" lower="-3.0718" upper="-0.0698" velocity="2.175" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-3.0718" soft_upper_limit="-0.0698" />
        <dynamics damping="0.8574335531845427" friction="0.5505421734792938"/>
    </joint>
    <link name="panda_link5">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link5.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link5.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="0.004376702418520862 0.027980434565417035 -0.03111189355113838" rpy="0 0 0"/>
        <mass value="1.322690369305703"/>
        <inertia ixx="0.02903580114186508" ixy="-0.00020803400204877107" ixz="-0.003087464679239718" iyy="0.02886688685029759" iyz="-0.00004934000387711991" izz="0.008483749737402683"/>
      </inertial>
    </link>
    <joint name="panda_joint5" type="revolute">
        <origin rpy="-1.5707963267948966 0 0" xyz="-0.0825 0.384 0" />
        <parent link="panda_link4" />
        <child link="panda_link5" />
        <axis xyz="0 0 1" />
        <limit effort="12.0" lower="-2.8973" upper="2.8973" velocity="2.61" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <dynamics damping="2.8476012069630756" friction="0.9403102898955926"/>
    </joint>
    <link name="panda_link6">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link6.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link6.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="0.0758599594404677 -0.014935142549747312 -0.013094207834301949" rpy="0 0 0"/>
        <mass value="1.7012040056260518"/>
        <inertia ixx="0.0015850664190835652" ixy="0.0002611053107097988" ixz="-0.0012039067730622857" iyy="0.005151875682386696" iyz="0.00015135814051628923" izz="0.005128947008131329"/>
      </inertial>
    </link>
    <joint name="panda_joint6" type="revolute">
        <origin rpy="1.5707963267948966 0 0" xyz="0 0 0" />
        <parent link="panda_link5" />
        <child link="panda_link6" />
        <axis xyz="0 0 1" />
        <limit effort="12.0" lower="-0.0175" upper="3.7525" velocity="2.61" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-0.0175" soft_upper_limit="3.7525" />
        <dynamics damping="2.3986907062967213" friction="2.240536989695883"/>
    </joint>
    <link name="panda_link7">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link7.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/link7.stl" />
            </geometry>
        </collision>
        <inertial>
        <origin xyz="0.01875249385916378 0.009095393885110905 0.11024419947664173" rpy="0 0 0"/>
        <mass value="1.2115980353235092"/>
        <inertia ixx="0.015989498508529355" ixy="-0.00016623868582035277" ixz="-0.0006318128859070854" iyy="0.016231188193900428" iyz="-0.0013745536637826247" izz="0.006165294206395247"/>
      </inertial>
    </link>
    <joint name="panda_joint7" type="revolute">
        <origin rpy="1.5707963267948966 0 0" xyz="0.088 0 0" />
        <parent link="panda_link6" />
        <child link="panda_link7" />
        <axis xyz="0 0 1" />
        <limit effort="12.0" lower="-2.8973" upper="2.8973" velocity="2.61" />
        <safety_controller k_position="100.0" k_velocity="40.0" soft_lower_limit="-2.8973" soft_upper_limit="2.8973" />
        <dynamics damping="2.3487649025640693" friction="1.880407252153571"/>
    </joint>
    <link name="panda_link8">
        
    </link>
    <joint name="panda_joint8" type="fixed">
        <origin rpy="0 0 0" xyz="0 0 0.107" />
        <parent link="panda_link7" />
        <child link="panda_link8" />
    </joint>
    <joint name="panda_hand_joint" type="fixed">
        <parent link="panda_link8" />
        <child link="panda_hand" />
        <origin rpy="0 0 -0.7853981633974483" xyz="0 0 0" />
    </joint>
    <link name="panda_hand">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/hand.dae" />
            </geometry>
        </visual>
        <collision>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/collision/hand.stl" />
            </geometry>
        </collision>
        
    </link>
    
    <link name="panda_hand_tcp">
	
    </link>
    <joint name="panda_hand_tcp_joint" type="fixed">
        <origin rpy="0 0 0" xyz="0 0 0.1034" />
        <parent link="panda_hand" />
        <child link="panda_hand_tcp" />
    </joint>
    <link name="panda_leftfinger">
        <visual>
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/finger.dae" />
            </geometry>
        </visual>
        
        <collision>
            <origin rpy="0 0 0" xyz="0 18.5e-3 11e-3" />
            <geometry>
                <box size="22e-3 15e-3 20e-3" />
            </geometry>
        </collision>
        
        <collision>
            <origin rpy="0 0 0" xyz="0 6.8e-3 2.2e-3" />
            <geometry>
                <box size="22e-3 8.8e-3 3.8e-3" />
            </geometry>
        </collision>
        
        <collision>
            <origin rpy="0.5235987755982988 0 0" xyz="0 15.9e-3 28.35e-3" />
            <geometry>
                <box size="17.5e-3 7e-3 23.5e-3" />
            </geometry>
        </collision>
        
        <collision>
            <origin rpy="0 0 0" xyz="0 7.58e-3 45.25e-3" />
            <geometry>
                <box size="17.5e-3 15.2e-3 18.5e-3" />
            </geometry>
        </collision>
        
    </link>
    <link name="panda_rightfinger">
        <visual>
            <origin rpy="0 0 3.141592653589793" xyz="0 0 0" />
            <geometry>
                <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/finger.dae" />
            </geometry>
        </visual>
        
        <collision>
            <origin rpy="0 0 0" xyz="0 -18.5e-3 11e-3" />
            <geometry>
                <box size="22e-3 15e-3 20e-3" />
            </geometry>
        </collision>
        
        <collision>
            <origin rpy="0 0 0" xyz="0 -6.8e-3 2.2e-3" />
            <geometry>
                <box size="22e-3 8.8e-3 3.8e-3" />
            </geometry>
        </collision>
        
        <collision>
            <origin rpy="-0.5235987755982988 0 0" xyz="0 -15.9e-3 28.35e-3" />
            <geometry>
                <box size="17.5e-3 7e-3 23.5e-3" />
            </geometry>
        </collision>
        
        <collision>
            <origin rpy="0 0 0" xyz="0 -7.58e-3 45.25e-3" />
            <geometry>
                <box size="17.5e-3 15.2e-3 18.5e-3" />
            </geometry>
        </collision>
        
    </link>
    <joint name="panda_finger_joint1" type="fixed">
        <parent link="panda_hand" />
        <child link="panda_leftfinger" />
        <origin rpy="0 0 0" xyz="0 0 0.0584" />
        </joint>
    <joint name="panda_finger_joint2" type="fixed">
        <parent link="panda_hand" />
        <child link="panda_rightfinger" />
        <origin rpy="0 0 0" xyz="0 0 0.0584" />
        </joint>
</robot>
