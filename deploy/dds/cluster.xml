<?xml version="1.0" encoding="utf-8"?>
<!-- GTOS across hosts: one network interface, no multicast, unicast discovery to listed peers.
     Use with CYCLONEDDS_URI=file:///usr/share/gtos/dds/cluster.xml (installed; see README.md).
     Required environment (participant creation fails with a message naming what is missing):
       GTOS_DDS_INTERFACE  this host's interface on the cluster network (eth0, ens3, ...)
       GTOS_DDS_PEERS      comma-separated hosts to send discovery to, no spaces, e.g.
                           "coord.lab,trainer.lab" or "10.0.0.5,10.0.0.6:7410". Listing a host on
                           one side of a pair suffices; names are resolved once, at start.
     Optional: GTOS_DDS_LEASE (default 10 s), GTOS_DDS_VERBOSITY, GTOS_DDS_LOG as in loopback.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${GTOS_DDS_INTERFACE:?set GTOS_DDS_INTERFACE to the cluster network interface, e.g. eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>49</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${GTOS_DDS_PEERS:?set GTOS_DDS_PEERS to comma-separated peer hosts}"/>
      </Peers>
      <!-- Longer than on loopback: a network hiccup shorter than the lease loses nothing. -->
      <LeaseDuration>${GTOS_DDS_LEASE:-10 s}</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>${GTOS_DDS_VERBOSITY:-none}</Verbosity>
      <OutputFile>${GTOS_DDS_LOG:-stderr}</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
