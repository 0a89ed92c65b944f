<?xml version="1.0" encoding="UTF-8"?>
<!-- auvmap on a shared network with multicast (a vehicle LAN, a ship's
     network, a test bench): Fast DDS's standard discovery, SPDP announced
     to the multicast group 239.255.0.1 on every interface. Use it where
     multicast crosses every link between the hosts. Point the processes at
     it with FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/dds-multicast.xml and run
     them with --transport default. -->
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
    <participant profile_name="auvmap_multicast" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>auvmap_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
