<?xml version="1.0" encoding="UTF-8"?>
<!--
  quadft's Fast DDS profile (Fast DDS 2.14, as in the rmw_fastrtps_cpp 8.4 Jazzy wheels): every
  socket on the loopback interface, shared memory between the processes of one host, nothing else.

  quad_msgs_py.isolation applies it to every node process the launcher starts and to in-process
  graphs, through FASTRTPS_DEFAULT_PROFILES_FILE (Fast DDS 2.x reads that name; FASTDDS_DEFAULT_PROFILES_FILE
  is Fast DDS 3's) with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT. Not LOCALHOST: for LOCALHOST
  rmw_fastrtps 8.4 (participant.cpp) appends its own UDPv4 transport without an interface allow list to
  whatever the profile declares, and that transport binds its sockets to 0.0.0.0 and to every
  interface's address. SYSTEM_DEFAULT leaves the participant to this profile. The test
  quad_msgs_py/test/test_transport.py lists the sockets the node processes open.

  Loaded once per process, when its first DDS participant is created (the first node of a context).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>quadft_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>quadft_udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- Input and output sockets bound to 127.0.0.1 (without a list: 0.0.0.0 and every interface). -->
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Initial peers are tried at the unicast ports of participant ids 0..31 of the domain: up to
             32 processes per graph find each other (rmw's LOCALHOST setting uses the same number). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="quadft_loopback" is_default_profile="true">
      <rtps>
        <!-- Only the two transports above: no UDPv6, and FASTDDS_BUILTIN_TRANSPORTS has no effect. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>quadft_shm</transport_id>
          <transport_id>quadft_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- Participant liveliness. A participant nothing has come from for leaseDuration (killed:
                 SIGKILL sends no goodbye) is dropped with its endpoints; every RTPS message from it
                 renews the lease, announcements every leaseAnnouncement do when it sends nothing else.
                 Measured on 2 cores at load averages of 8-16 (docs/security.md): Fast DDS's default
                 (20 s lease, 3 s announcements) kept a SIGKILLed publisher in the graph 19.1-19.9 s;
                 these values 2.9-4.0 s (12 kills, with and without 2 CPU hogs). No live participant
                 was dropped in 90 s runs with 2 CPU hogs and busy SCHED_BATCH publishers at 4, 3 or
                 even 2 s; 4 s keeps a margin for a node starved of CPU. A clean exit is seen at once. -->
            <leaseDuration>
              <sec>4</sec>
              <nanosec>0</nanosec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
              <nanosec>0</nanosec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- Discovery by unicast on loopback only: an explicit unicast locator means no multicast
               locator (239.255.0.1) is created, and announcements go to the initial peer 127.0.0.1. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
