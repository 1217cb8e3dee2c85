<?xml version="1.0" encoding="UTF-8" ?>
<!-- UDP on the loopback interface only: unicast discovery to 127.0.0.1, no multicast, no shared
     memory. The default of every participant mapless starts (tests, demo, benchmarks). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>mapless_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- Participant ids probed at each initial peer: 4 by default, too few for 8 agents. -->
        <maxInitialPeersRange>40</maxInitialPeersRange>
        <!-- Socket receive buffers of 4 MiB (the kernel caps them at net.core.rmem_max): a process
             descheduled for a few ms on a loaded machine must not lose datagrams of a run at
             thousands of ticks/s. The lockstep repairs its own losses; an observer (mapless-view)
             cannot wait for repairs that come after the writer's history has moved on. -->
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="mapless_udp_loopback">
      <rtps>
        <userTransports>
          <transport_id>mapless_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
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
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
