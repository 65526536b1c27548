<?xml version="1.0" encoding="utf-8"?>
<!-- DDS Security for GTOS: a fragment to list after a network config in CYCLONEDDS_URI, e.g.
       CYCLONEDDS_URI=file:///usr/share/gtos/dds/cluster.xml,file:///usr/share/gtos/dds/security.xml
     Needs (see README.md):
       GTOS_DDS_SECURITY_DIR  the folder made by deploy/security/make-security.sh
       GTOS_DDS_IDENTITY      this process's identity there (coordinator, worker, trainer, client)
       GTOS_DDS_SECURITY_LIBDIR  optional: where libdds_security_{auth,ac,crypto}.so are
                                 (default: Debian's /usr/lib/x86_64-linux-gnu/libddsc0debian)
     A missing or bad file makes participant creation fail. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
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
  </Domain>
</CycloneDDS>
