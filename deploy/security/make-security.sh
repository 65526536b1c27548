#!/usr/bin/env bash
# Makes the DDS Security material for GTOS with openssl: CAs, one identity (key + certificate) per
# participant, and the governance and permissions documents, S/MIME-signed by the permissions CA
# as Cyclone DDS expects. Point deploy/dds/secure-*.xml at the result with GTOS_DDS_SECURITY_DIR.
# Run with --help for the layout. Idempotent: existing keys and certificates are kept; the
# documents are rewritten and re-signed only when their content changes.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: make-security.sh DIR [options]

Creates (or completes) the DDS Security material in DIR:
  DIR/ca/identity_ca.key, DIR/ca/permissions_ca.key   CA private keys: keep them off the hosts
  DIR/identity_ca.pem                 signs the participants' identity certificates
  DIR/permissions_ca.pem              signs governance.p7s and permissions.p7s
  DIR/governance.xml, .p7s            domain and topic rules (the .p7s is what Cyclone reads)
  DIR/permissions.xml, .p7s           one grant per identity in DIR/identities/
  DIR/identities/NAME/key.pem, cert.pem   one identity per participant name
  DIR/intruder/...                    the same layout for a participant "intruder" whose CAs are
                                      different ones: valid-looking but foreign, for tests
Copy DIR without ca/ to every host; a process uses one identity (GTOS_DDS_IDENTITY=NAME).

options:
  --participants "A B ..."  identity names (default: "coordinator worker trainer client");
                            names already in DIR/identities/ keep their grants
  --readonly "A B ..."      identities that may only subscribe (default: none)
  --domains MIN-MAX         DDS domain ids the documents cover (default: 0-230)
  --topics PATTERN          topic expression of the grants and governance rule (default: gtos_*)
  --days N                  validity of new CAs and certificates (default: 3650)
  --no-intruder             do not make DIR/intruder/
  -h, --help                this text

Exit status: 0 done, 1 error (message on stderr), 2 bad usage.
EOF
}

die() { echo "make-security.sh: error: $*" >&2; exit 1; }
bad_usage() { echo "make-security.sh: $*" >&2; echo "try: make-security.sh --help" >&2; exit 2; }

DIR=""
PARTICIPANTS="coordinator worker trainer client"
READONLY=""
DOMAINS="0-230"
TOPICS="gtos_*"
DAYS=3650
INTRUDER=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --participants) [[ $# -ge 2 ]] || bad_usage "--participants needs a value"; PARTICIPANTS="$2"; shift 2 ;;
    --readonly) [[ $# -ge 2 ]] || bad_usage "--readonly needs a value"; READONLY="$2"; shift 2 ;;
    --domains) [[ $# -ge 2 ]] || bad_usage "--domains needs a value"; DOMAINS="$2"; shift 2 ;;
    --topics) [[ $# -ge 2 ]] || bad_usage "--topics needs a value"; TOPICS="$2"; shift 2 ;;
    --days) [[ $# -ge 2 ]] || bad_usage "--days needs a value"; DAYS="$2"; shift 2 ;;
    --no-intruder) INTRUDER=0; shift ;;
    -*) bad_usage "unknown option '$1'" ;;
    *) [[ -z "$DIR" ]] || bad_usage "one DIR only (got '$DIR' and '$1')"; DIR="$1"; shift ;;
  esac
done
[[ -n "$DIR" ]] || bad_usage "missing DIR"
command -v openssl >/dev/null || die "openssl not found (apt-get install openssl)"
[[ "$DOMAINS" =~ ^([0-9]+)-([0-9]+)$ ]] || bad_usage "--domains wants MIN-MAX, got '$DOMAINS'"
DOMAIN_MIN=${BASH_REMATCH[1]}
DOMAIN_MAX=${BASH_REMATCH[2]}
(( DOMAIN_MIN <= DOMAIN_MAX && DOMAIN_MAX <= 232 )) || bad_usage "--domains: need MIN <= MAX <= 232"
[[ "$DAYS" =~ ^[1-9][0-9]*$ ]] || bad_usage "--days wants a positive integer, got '$DAYS'"
[[ "$TOPICS" =~ ^[A-Za-z0-9_*?/-]+$ ]] || bad_usage "--topics: letters, digits, _ - / * ? only"
for name in $PARTICIPANTS $READONLY; do
  [[ "$name" =~ ^[a-z][a-z0-9_-]*$ ]] || bad_usage "identity name '$name': use [a-z][a-z0-9_-]*"
  [[ "$name" != intruder ]] || bad_usage "'intruder' is reserved for the foreign test identity"
done
for name in $READONLY; do
  [[ " $PARTICIPANTS " == *" $name "* ]] || [[ -d "$DIR/identities/$name" ]] ||
    bad_usage "--readonly '$name' is not a participant"
done

umask 077
ORG="GTOS"

# A self-signed CA in $1/<base>.pem with its key in $1/ca/<base>.key, unless present.
make_ca() {
  local root="$1" base="$2" cn="$3"
  mkdir -p "$root/ca"
  if [[ -f "$root/$base.pem" && -f "$root/ca/$base.key" ]]; then return; fi
  [[ ! -f "$root/$base.pem" && ! -f "$root/ca/$base.key" ]] ||
    die "$root: one of $base.pem and ca/$base.key exists without the other; remove it"
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$root/ca/$base.key" 2>/dev/null
  openssl req -x509 -new -sha256 -key "$root/ca/$base.key" -days "$DAYS" \
    -subj "/O=$ORG/CN=$cn" -out "$root/$base.pem"
  chmod 644 "$root/$base.pem"
  echo "made $root/$base.pem"
}

# An identity key and certificate signed by $root's identity CA, unless present and valid.
make_identity() {
  local root="$1" name="$2" d="$1/identities/$2"
  mkdir -p "$d"
  if [[ -f "$d/cert.pem" && -f "$d/key.pem" ]]; then
    openssl verify -CAfile "$root/identity_ca.pem" "$d/cert.pem" >/dev/null 2>&1 ||
      die "$d/cert.pem is not signed by $root/identity_ca.pem (or expired); remove $d to remake it"
    return
  fi
  [[ ! -f "$d/cert.pem" && ! -f "$d/key.pem" ]] ||
    die "$d: one of key.pem and cert.pem exists without the other; remove $d to remake it"
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$d/key.pem" 2>/dev/null
  openssl req -new -sha256 -key "$d/key.pem" -subj "/O=$ORG/CN=$name" |
    openssl x509 -req -sha256 -CA "$root/identity_ca.pem" -CAkey "$root/ca/identity_ca.key" \
      -set_serial "0x$(openssl rand -hex 8)" -days "$DAYS" -out "$d/cert.pem" 2>/dev/null
  chmod 644 "$d/cert.pem"
  echo "made $d/cert.pem"
}

# Writes $2 from stdin when the content differs, then (re)signs it into $2 minus .xml plus .p7s
# when the signature is missing, stale or not by $root's permissions CA.
write_signed() {
  local root="$1" xml="$2" p7s="${2%.xml}.p7s" tmp
  tmp=$(mktemp "$xml.XXXXXX")
  cat >"$tmp"
  if [[ -f "$xml" ]] && cmp -s "$tmp" "$xml"; then
    rm -f "$tmp"
  else
    chmod 644 "$tmp"
    mv "$tmp" "$xml"
    rm -f "$p7s"
  fi
  if [[ -f "$p7s" ]] && openssl smime -verify -text -in "$p7s" -CAfile "$root/permissions_ca.pem" \
       -out "$p7s.check" >/dev/null 2>&1 && tr -d '\r' <"$p7s.check" | cmp -s - "$xml"; then
    rm -f "$p7s.check"
    return
  fi
  rm -f "$p7s.check"
  openssl smime -sign -text -in "$xml" -out "$p7s" \
    -signer "$root/permissions_ca.pem" -inkey "$root/ca/permissions_ca.key"
  chmod 644 "$p7s"
  echo "signed $p7s"
}

topic_rule() {  # the protection every GTOS topic gets; access itself is up to the grants
  cat <<EOF
        <topic_rule>
          <topic_expression>$1</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
EOF
}

governance() {
  cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<!-- GTOS DDS Security governance, made by deploy/security/make-security.sh: edit the script,
     not this file (the signed copy is governance.p7s). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
EOF
  topic_rule "$TOPICS"
  echo "        <!-- Any other topic: the same protection, and no grant allows it. -->"
  topic_rule "*"
  cat <<EOF
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}

# Validity of the grants: that of the permissions CA, so that reruns write the same document.
iso_date() { date -u -d "$(openssl x509 -noout "$1" -in "$2" | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S; }

rule_block() {  # publish|subscribe
  cat <<EOF
        <$1>
          <topics><topic>$TOPICS</topic></topics>
          <partitions><partition>*</partition></partitions>
        </$1>
EOF
}

permissions() {
  local root="$1" readonly="$2" from until name d
  from=$(iso_date -startdate "$root/permissions_ca.pem")
  until=$(iso_date -enddate "$root/permissions_ca.pem")
  cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<!-- GTOS DDS Security permissions, made by deploy/security/make-security.sh from the identities
     in identities/ (the signed copy is permissions.p7s). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
EOF
  for d in "$root"/identities/*/; do
    name=$(basename "$d")
    cat <<EOF
    <grant name="gtos_$name">
      <subject_name>CN=$name,O=$ORG</subject_name>
      <validity><not_before>$from</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range></domains>
EOF
    [[ " $readonly " == *" $name "* ]] || rule_block publish
    rule_block subscribe
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
EOF
  done
  cat <<EOF
  </permissions>
</dds>
EOF
}

# One complete tree: CAs, identities, signed documents.
make_tree() {
  local root="$1" names="$2" readonly="$3" cn="$4" name
  mkdir -p "$root/identities"
  make_ca "$root" identity_ca "$cn Identity CA"
  make_ca "$root" permissions_ca "$cn Permissions CA"
  for name in $names; do make_identity "$root" "$name"; done
  governance | write_signed "$root" "$root/governance.xml"
  permissions "$root" "$readonly" | write_signed "$root" "$root/permissions.xml"
  chmod 755 "$root" "$root/identities" "$root"/identities/*/
}

mkdir -p "$DIR" || die "cannot create $DIR"
[[ -w "$DIR" ]] || die "$DIR is not writable"
DIR=$(cd "$DIR" && pwd)
make_tree "$DIR" "$PARTICIPANTS" "$READONLY" "GTOS"
if (( INTRUDER )); then
  # Same names and rules, but its own CAs: it can start, yet nobody of DIR trusts it.
  make_tree "$DIR/intruder" "intruder" "" "Intruder"
fi
echo "DDS Security material in $DIR (identities: $(ls "$DIR/identities" | tr '\n' ' '))"
