<?xml version="1.0" encoding="UTF-8"?>
<!-- auvmap where multicast is absent or costly and the fleet is more than
     a few hosts (acoustic and radio links, satellite, VPNs): every process
     is a client of a Fast DDS discovery server, which tells each who the
     others are, so discovery costs one exchange per participant with the
     server instead of announcements to every peer. Data still flows
     directly between the processes. Run the server on a host every other
     can reach (the shore station or the support ship):
         fastdds discovery -i 0 -l 192.168.10.1 -p 11811
     (fastdds-tools; server id 0 has the GUID prefix below). Replace the
     address and port with the server's, point the processes at this file
     with FASTRTPS_DEFAULT_PROFILES_FILE and run them with --transport
     default. A second server for redundancy: run it with -i 1 and add a
     RemoteServer with prefix 44.53.01.5f.45.50.52.4f.53.49.4d.41. -->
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
    <participant profile_name="auvmap_discovery_client" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>auvmap_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>192.168.10.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
