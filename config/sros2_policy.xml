<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 access-control policy of coop_transport (docs/robustness.md, "Security"): each node
     may publish and subscribe exactly the topics of the docs/ros-interface.md's "Topics" table
     (transport_common/ros/interfaces.py): no other process can publish a plan,
     an announcement, a state or a command, and a robot only its own command.
     Every robot may publish /ready (one topic), so a compromised robot could
     still claim another's id: the robot agents refuse implausible
     announcements. One enclave per node; robot_0 .. robot_3 cover the shipped
     scenarios (add more alike). -->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/coop_transport/planner">
      <profiles>
        <profile ns="/" node="planner">
          <topics publish="ALLOW">
            <topic>/plan</topic>
            <topic>/plan_markers</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <!-- Serving goals (parameter serve): the system's state to plan from and to
               follow the goal, and the /transport_object action. -->
          <topics subscribe="ALLOW">
            <topic>/clock</topic>
            <topic>/object/odom</topic>
            <topic>/ready</topic>
            <topic>/robot_0/joint_states</topic>
            <topic>/robot_1/joint_states</topic>
            <topic>/robot_2/joint_states</topic>
            <topic>/robot_3/joint_states</topic>
          </topics>
          <actions execute="ALLOW">
            <action>/transport_object</action>
          </actions>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/coop_transport/sim">
      <profiles>
        <profile ns="/" node="sim">
          <topics publish="ALLOW">
            <topic>/object/odom</topic>
            <topic>/clock</topic>
            <topic>/safety</topic>
            <topic>/footprint</topic>
            <topic>/workspace_markers</topic>
            <topic>/robot_0/joint_states</topic>
            <topic>/robot_0/grasp_wrench</topic>
            <topic>/robot_1/joint_states</topic>
            <topic>/robot_1/grasp_wrench</topic>
            <topic>/robot_2/joint_states</topic>
            <topic>/robot_2/grasp_wrench</topic>
            <topic>/robot_3/joint_states</topic>
            <topic>/robot_3/grasp_wrench</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/plan</topic>
            <topic>/ready</topic>
            <topic>/robot_0/effort_command</topic>
            <topic>/robot_1/effort_command</topic>
            <topic>/robot_2/effort_command</topic>
            <topic>/robot_3/effort_command</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/coop_transport/robot_0">
      <profiles>
        <profile ns="/robot_0" node="robot">
          <topics publish="ALLOW">
            <topic>effort_command</topic>
            <topic>/ready</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/plan</topic>
            <topic>/ready</topic>
            <topic>/object/odom</topic>
            <topic>joint_states</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/coop_transport/robot_1">
      <profiles>
        <profile ns="/robot_1" node="robot">
          <topics publish="ALLOW">
            <topic>effort_command</topic>
            <topic>/ready</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/plan</topic>
            <topic>/ready</topic>
            <topic>/object/odom</topic>
            <topic>joint_states</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/coop_transport/robot_2">
      <profiles>
        <profile ns="/robot_2" node="robot">
          <topics publish="ALLOW">
            <topic>effort_command</topic>
            <topic>/ready</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/plan</topic>
            <topic>/ready</topic>
            <topic>/object/odom</topic>
            <topic>joint_states</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/coop_transport/robot_3">
      <profiles>
        <profile ns="/robot_3" node="robot">
          <topics publish="ALLOW">
            <topic>effort_command</topic>
            <topic>/ready</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/plan</topic>
            <topic>/ready</topic>
            <topic>/object/odom</topic>
            <topic>joint_states</topic>
            <topic>/clock</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/coop_transport/transport_run_monitor">
      <profiles>
        <profile ns="/" node="transport_run_monitor">
          <topics subscribe="ALLOW">
            <topic>/plan</topic>
            <topic>/ready</topic>
            <topic>/object/odom</topic>
          </topics>
          <topics publish="ALLOW">
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>

