<?xml version="1.0" encoding="UTF-8" ?>
<!-- Shared memory only: every participant on this host, nothing on any network interface. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>mapless_shm</transport_id>
        <type>SHM</type>
        <!-- Each participant's segment, 16 MiB: a training round of 64 environments writes 64
             rollouts of about 106 KB each (6.8 MB) at once; a 4 MiB segment overflowed, its
             messages were dropped and repaired later, and training ran 20-40 % slower than over
             loopback UDP. Each process touches all of its segment: a run of 8 agents, the
             simulator and the trainer holds 160 MiB of /dev/shm (a container's default of 64 MiB
             is too small: docker run shm-size 256m). -->
        <segment_size>16777216</segment_size>
        <!-- Messages up to 1 MiB go whole: without this, Fast DDS 2.9 sent a 64-environment scan
             batch (92 KB) or a rollout (106 KB) as DATA_FRAG fragments that the reader copied
             back together. Measured on the 64-environment training pair: 2.5 % less CPU, about
             3 % faster (three interleaved pairs). -->
        <maxMessageSize>1048576</maxMessageSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="mapless_shm">
      <rtps>
        <userTransports>
          <transport_id>mapless_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
