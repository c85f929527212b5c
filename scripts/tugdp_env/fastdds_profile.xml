<?xml version="1.0" encoding="UTF-8" ?>
<!-- tugdp's Fast DDS defaults (set through FASTRTPS_DEFAULT_PROFILES_FILE by scripts/tugdp).
     A reliable writer asks its readers for acknowledgements every 50 ms instead of every 3 s,
     so a node that exits after its last message knows within milliseconds that the recorder
     has it (Publisher.wait_for_all_acked), and a late joiner gets its history at once.
     A participant that stops announcing itself for 3 s (its process was killed: a tug gone
     silent) is removed, with its readers, instead of after the default 20 s, so the others'
     writers stop waiting for its acknowledgements well before the end of the run.
     ROS QoS settings still come from the code (RMW_FASTRTPS_USE_QOS_FROM_XML unset). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="tugdp_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration>
            <sec>3</sec>
            <nanosec>0</nanosec>
          </leaseDuration>
          <leaseAnnouncement>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="tugdp_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
