<?xml version="1.0" encoding="UTF-8"?>
<!-- auvmap where multicast does not cross the links (routed networks,
     radio and acoustic modems, many VPNs): discovery by unicast to a list
     of initial peers, the addresses of every host of the fleet. Replace
     the example addresses below with yours (`auvmap fleet` writes this
     file with the fleet file's addresses itself), point the processes at
     it with FASTRTPS_DEFAULT_PROFILES_FILE, run them with --transport
     default. Each address is tried at the well-known ports of the first
     participants of the domain, so keep a few processes per host. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- UDP only: hosts meet over the network. Fast DDS's default also
         offers shared memory, which joins every process of one machine,
         network namespaces included, whatever the network does. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>auvmap_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="auvmap_unicast" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>auvmap_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>192.168.10.1</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.11</address></udpv4></locator>
            <locator><udpv4><address>192.168.10.12</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
