<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS on loopback only, the way mapless's udp_loopback profile discovers: unicast to
     127.0.0.1 (Cyclone probes participant indices 0..MaxAutoParticipantIndex there, as Fast DDS
     probes its maxInitialPeersRange), no multicast, no shared memory. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Internal>
      <!-- 4 MiB socket receive buffers, as mapless's udp_loopback profile asks: a reader of a run
           at thousands of ticks/s must not lose datagrams while it is descheduled. -->
      <SocketReceiveBufferSize min="4MB"/>
    </Internal>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
