<?xml version="1.0" encoding="utf-8"?>
<!-- Cyclone config for a "host" in a network namespace made by deploy/netns/netns.sh: its veth
     end, no multicast, the other end as unicast peer. `netns.sh exec HOST CMD` sets
       GTOS_NETNS_IF    the veth end in this namespace (gtos-veth1 or gtos-veth2)
       GTOS_NETNS_PEER  the other end's address (10.77.0.2 or 10.77.0.1)
     and CYCLONEDDS_URI to this file unless it is already set. The lease is short (3 s) so that a
     cut link is noticed quickly; GTOS_DDS_LEASE overrides it. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${GTOS_NETNS_IF:?run through netns.sh exec, or set GTOS_NETNS_IF}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>49</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${GTOS_NETNS_PEER:?run through netns.sh exec, or set GTOS_NETNS_PEER}"/>
      </Peers>
      <LeaseDuration>${GTOS_DDS_LEASE:-3 s}</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>${GTOS_DDS_VERBOSITY:-none}</Verbosity>
      <OutputFile>${GTOS_DDS_LOG:-stderr}</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
