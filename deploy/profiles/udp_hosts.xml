<?xml version="1.0" encoding="UTF-8" ?>
<!-- UDP between hosts you name, for a robot network: this host's address in the whitelist, and
     every host's address as an initial peer (unicast discovery, no multicast). A template: replace
     SELF_ADDRESS and the PEER_ADDRESS locators (one per host) before use, e.g. with sed, and pass
     it with `--profile FILE.xml:mapless_udp_hosts`. tests/dds/netns_test.sh fills it for test hosts
     in network namespaces it creates. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>mapless_udp_hosts</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>SELF_ADDRESS</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>40</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="mapless_udp_hosts">
      <rtps>
        <userTransports>
          <transport_id>mapless_udp_hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>SELF_ADDRESS</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <!-- PEERS -->
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>SELF_ADDRESS</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
