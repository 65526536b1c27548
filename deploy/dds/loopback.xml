<?xml version="1.0" encoding="utf-8"?>
<!-- GTOS on one machine: every process on loopback, no multicast, unicast discovery to
     127.0.0.1. Use with CYCLONEDDS_URI=file://$PWD/deploy/dds/loopback.xml (see README.md).
     Optional environment:
       GTOS_DDS_LEASE      participant lease, how soon a crashed process is noticed (default 2 s)
       GTOS_DDS_VERBOSITY  Cyclone tracing: none (default), warning, info, config, finest
       GTOS_DDS_LOG        where tracing goes: a file name, stdout or stderr (default stderr) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Without multicast, "auto" is what makes unicast discovery work (fixed port numbers);
           the default maximum index 9 would stop the 11th process on this host. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>49</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
      <LeaseDuration>${GTOS_DDS_LEASE:-2 s}</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>${GTOS_DDS_VERBOSITY:-none}</Verbosity>
      <OutputFile>${GTOS_DDS_LOG:-stderr}</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
