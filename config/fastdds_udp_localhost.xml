<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS over UDP on the loopback interface only, without the shared-memory transport.

  Why: with shared memory, a writer can block for good on the port mutex of a reader whose
  process was killed while holding it (Fast DDS 2.14, SharedMemManager::Port::regenerate_port;
  seen here: the sim's /clock stopped after a member was SIGKILLed; docs/reliability.md). In
  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps adds its own shared-memory transport,
  so this profile goes with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT:

    export ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT
    export FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/config/fastdds_udp_localhost.xml

  Discovery is unicast to 127.0.0.1 (the ports of participants 0-63 of the domain): no
  multicast, nothing leaves the host, as LOCALHOST.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>loopback_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
      <maxInitialPeersRange>64</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="hrl_search_udp_localhost" is_default_profile="true">
    <rtps>
      <builtin>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </initialPeersList>
      </builtin>
      <userTransports>
        <transport_id>loopback_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
