<?xml version="1.0" encoding="UTF-8"?>
<!-- Shared memory between processes on one host, UDPv4 to others. Opt-in: without a profile the
     processes use loopback UDP only, because a process stopped (SIGSTOP, a debugger) or killed
     while holding one of Fast DDS's shared-memory port mutexes makes its peers on the host abort
     about a second later ("Interprocess mutex timeout when locking"). Use it only where every
     process on the host is trusted not to stall. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="shared_memory_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>shm</transport_id>
          <transport_id>udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
