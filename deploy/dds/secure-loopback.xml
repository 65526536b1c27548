<?xml version="1.0" encoding="utf-8"?>
<!-- GTOS on one machine with DDS Security: loopback.xml plus security.xml in one file.
     Use with CYCLONEDDS_URI=file://$PWD/deploy/dds/secure-loopback.xml and
       GTOS_DDS_SECURITY_DIR  the folder made by deploy/security/make-security.sh
       GTOS_DDS_IDENTITY      this process's identity (coordinator, worker, trainer, client)
       GTOS_DDS_SECURITY_LIBDIR  optional, where libdds_security_*.so are (default: Debian's)
     and optionally GTOS_DDS_LEASE, GTOS_DDS_VERBOSITY, GTOS_DDS_LOG (see loopback.xml). -->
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
    <Security>
      <Authentication>
        <Library path="${GTOS_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${GTOS_DDS_SECURITY_DIR:?set GTOS_DDS_SECURITY_DIR (see deploy/dds/README.md)}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${GTOS_DDS_SECURITY_DIR:?set GTOS_DDS_SECURITY_DIR (see deploy/dds/README.md)}/identities/${GTOS_DDS_IDENTITY:?set GTOS_DDS_IDENTITY}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${GTOS_DDS_SECURITY_DIR:?set GTOS_DDS_SECURITY_DIR (see deploy/dds/README.md)}/identities/${GTOS_DDS_IDENTITY:?set GTOS_DDS_IDENTITY}/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="${GTOS_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${GTOS_DDS_SECURITY_DIR:?set GTOS_DDS_SECURITY_DIR (see deploy/dds/README.md)}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${GTOS_DDS_SECURITY_DIR:?set GTOS_DDS_SECURITY_DIR (see deploy/dds/README.md)}/governance.p7s</Governance>
        <Permissions>file:${GTOS_DDS_SECURITY_DIR:?set GTOS_DDS_SECURITY_DIR (see deploy/dds/README.md)}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="${GTOS_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
    <Tracing>
      <Verbosity>${GTOS_DDS_VERBOSITY:-none}</Verbosity>
      <OutputFile>${GTOS_DDS_LOG:-stderr}</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
