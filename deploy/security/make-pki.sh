#!/usr/bin/env bash
# Makes the DDS-Security material for an EdgeFlight stack (Fast DDS builtin plugins PKI-DH,
# Access-Permissions, AES-GCM-GMAC): an identity CA, a permissions CA, one identity per role,
# the signed governance document and one signed permissions document per role.
#
#   deploy/security/make-pki.sh OUTDIR [--days N] [--domains MIN-MAX] [--test-identities]
#
#   --days N            validity of the certificates and of the permission grants (default 365)
#   --domains MIN-MAX   DDS domain ids the governance and the grants cover (default 0-232)
#   --test-identities   also make two identities that must be refused, for tests, both with
#                       valid permissions so that a refusal can only come from the certificate:
#                       OUTDIR/expired (signed by the identity CA, validity over: its participant
#                       cannot start) and OUTDIR/rogue/air (an impostor "air" signed by another CA,
#                       in a tree that trusts that CA: it starts, and no genuine peer accepts it)
#
# Layout (a process takes `--security OUTDIR/ROLE`):
#   OUTDIR/identity_ca.cert.pem  OUTDIR/permissions_ca.cert.pem  OUTDIR/governance.p7s
#   OUTDIR/ROLE/cert.pem  OUTDIR/ROLE/key.pem  OUTDIR/ROLE/permissions.p7s   (ROLE: air ground recorder viewer)
#   OUTDIR/ca/            the CA keys: they sign, they never leave the machine that makes the PKI
# Existing CAs in OUTDIR are reused, so running it again renews identities and documents
# without invalidating the other roles' certificates.
set -euo pipefail

usage() { sed -n '2,20p' "$0"; }
OUT=""
DAYS=365
DOMAIN_MIN=0
DOMAIN_MAX=232
TEST_IDS=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --days) DAYS="$2"; shift 2 ;;
    --domains) DOMAIN_MIN="${2%-*}"; DOMAIN_MAX="${2#*-}"; shift 2 ;;
    --test-identities) TEST_IDS=1; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "make-pki.sh: unknown option '$1'" >&2; exit 2 ;;
    *) [[ -z "$OUT" ]] || { echo "make-pki.sh: one OUTDIR only" >&2; exit 2; }; OUT="$1"; shift ;;
  esac
done
[[ -n "$OUT" ]] || { usage >&2; exit 2; }
[[ "$DAYS" =~ ^[0-9]+$ && "$DAYS" -ge 1 ]] || { echo "make-pki.sh: --days must be a positive integer" >&2; exit 2; }
[[ "$DOMAIN_MIN" =~ ^[0-9]+$ && "$DOMAIN_MAX" =~ ^[0-9]+$ && "$DOMAIN_MIN" -le "$DOMAIN_MAX" && "$DOMAIN_MAX" -le 232 ]] ||
  { echo "make-pki.sh: --domains must be MIN-MAX within 0-232" >&2; exit 2; }
command -v openssl > /dev/null || { echo "make-pki.sh: openssl not found" >&2; exit 1; }

mkdir -p "$OUT/ca"
chmod 700 "$OUT/ca"
CA="$OUT/ca"
ORG="EdgeFlight"

# EC P-256: what the builtin PKI-DH plugin's examples use, and cheap to verify on a small vehicle.
new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" 2> /dev/null; chmod 600 "$1"; }

# make_ca NAME CN: self-signed CA certificate NAME.cert.pem, key in ca/NAME.key.pem (kept if present).
# digitalSignature: the permissions CA signs the S/MIME documents itself, and an S/MIME signer
# without it is refused ("unsuitable certificate purpose").
make_ca() {
  local name="$1" cn="$2"
  if [[ -f "$CA/$name.key.pem" && -f "$CA/$name.cert.pem" ]]; then
    return
  fi
  new_key "$CA/$name.key.pem"
  openssl req -new -x509 -key "$CA/$name.key.pem" -out "$CA/$name.cert.pem" -days $((DAYS * 5)) \
    -subj "/O=$ORG/CN=$cn" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" 2> /dev/null
}

# openssl ca needs a little database; it is the only openssl command that sets arbitrary
# start and end dates (an expired identity for the tests).
ca_conf() {  # ca_conf CA_NAME -> path of an openssl ca config issuing from that CA
  local name="$1"
  local db="$CA/$name.db"
  mkdir -p "$db"
  [[ -f "$db/index.txt" ]] || : > "$db/index.txt"
  [[ -f "$db/serial" ]] || openssl rand -hex 16 > "$db/serial"
  cat > "$db/openssl.cnf" <<CNF
[ca]
default_ca = this
[this]
dir = $db
database = $db/index.txt
serial = $db/serial
new_certs_dir = $db
certificate = $CA/$name.cert.pem
private_key = $CA/$name.key.pem
default_md = sha256
policy = anything
unique_subject = no
copy_extensions = none
x509_extensions = identity_ext
[anything]
organizationName = optional
commonName = supplied
[identity_ext]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
CNF
  echo "$db/openssl.cnf"
}

# issue DIR CN CA_NAME STARTDATE ENDDATE: DIR/key.pem and DIR/cert.pem (subject /O=EdgeFlight/CN=CN)
# signed by CA_NAME. Dates are YYYYMMDDHHMMSSZ.
issue() {
  local role="$1" cn="$2" ca_name="$3" start="$4" end="$5"
  mkdir -p "$OUT/$role"
  new_key "$OUT/$role/key.pem"
  openssl req -new -key "$OUT/$role/key.pem" -subj "/O=$ORG/CN=$cn" -out "$OUT/$role/cert.csr" 2> /dev/null
  openssl ca -batch -config "$(ca_conf "$ca_name")" -in "$OUT/$role/cert.csr" -out "$OUT/$role/cert.pem" \
    -startdate "$start" -enddate "$end" -notext > /dev/null 2>&1 ||
    { echo "make-pki.sh: signing the $role identity failed" >&2; exit 1; }
  rm -f "$OUT/$role/cert.csr"
}

# The certificate subject /O=EdgeFlight/CN=ROLE as Fast DDS 2.9 compares it with the grant's
# subject_name: RFC 2253 order (last RDN first), attribute by attribute in that order.
subject_of() { echo "CN=$1, O=$ORG"; }

utc() { date -u -d "$1" +%Y%m%d%H%M%SZ; }
xml_time() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }
NOW_START=$(utc "-5 minutes")    # a little slack for clocks that are not quite in step
NOW_END=$(utc "+$DAYS days")
GRANT_FROM=$(xml_time "-5 minutes")
GRANT_TO=$(xml_time "+$DAYS days")

# S/MIME signature by the permissions CA: what Access-Permissions checks on both documents.
sign() {  # sign IN.xml OUT.p7s
  openssl smime -sign -in "$1" -text -out "$2" -signer "$CA/permissions_ca.cert.pem" \
    -inkey "$CA/permissions_ca.key.pem" 2> /dev/null ||
    { echo "make-pki.sh: signing $1 failed" >&2; exit 1; }
  # The check Access-Permissions makes at start-up, made here so a bad document fails now.
  openssl smime -verify -in "$2" -CAfile "$CA/permissions_ca.cert.pem" -out /dev/null 2> /dev/null ||
    { echo "make-pki.sh: $2 does not verify against the permissions CA" >&2; exit 1; }
}

topics_xml() {  # topics_xml "PATTERN PATTERN ..." -> <topic> lines (read -a: the patterns are never globbed)
  local p patterns
  read -ra patterns <<< "$1"
  for p in "${patterns[@]}"; do printf '              <topic>%s</topic>\n' "$p"; done
}

# grant_xml ROLE "PUB PATTERNS" "SUB PATTERNS"
grant_xml() {
  local role="$1" pub="$2" sub="$3"
  cat <<XML
    <grant name="edgeflight_$role">
      <subject_name>$(subject_of "$role")</subject_name>
      <validity>
        <not_before>$GRANT_FROM</not_before>
        <not_after>$GRANT_TO</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range>
        </domains>
$(if [[ -n "$pub" ]]; then printf '        <publish>\n          <topics>\n%s\n          </topics>\n        </publish>\n' "$(topics_xml "$pub")"; fi)
$(if [[ -n "$sub" ]]; then printf '        <subscribe>\n          <topics>\n%s\n          </topics>\n        </subscribe>\n' "$(topics_xml "$sub")"; fi)
      </allow_rule>
      <default>DENY</default>
    </grant>
XML
}

# permissions ROLE "PUB" "SUB": ROLE/permissions.xml and its signed ROLE/permissions.p7s.
permissions() {
  local role="$1"
  mkdir -p "$OUT/$role"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    grant_xml "$@"
    echo '  </permissions>'
    echo '</dds>'
  } > "$OUT/$role/permissions.xml"
  sign "$OUT/$role/permissions.xml" "$OUT/$role/permissions.p7s"
}

make_ca identity_ca "EdgeFlight Identity CA"
make_ca permissions_ca "EdgeFlight Permissions CA"
cp "$CA/identity_ca.cert.pem" "$OUT/identity_ca.cert.pem"
cp "$CA/permissions_ca.cert.pem" "$OUT/permissions_ca.cert.pem"

# Governance: who may join and what is protected, the same for every participant.
#  - unauthenticated participants are refused and joining needs a valid grant;
#  - discovery and liveliness traffic is encrypted (topic names and endpoint QoS are not
#    visible on the wire);
#  - rtps_protection SIGN: every RTPS message carries a GMAC, which covers the INFO_TS
#    submessages (source timestamps drive every latency and input-age figure) that submessage
#    protection leaves alone, and drops a stranger's datagram before it is parsed; ENCRYPT would
#    encrypt the already encrypted payloads a second time;
#  - payloads of every topic encrypted; commands, references, status, heartbeats and node info
#    also get their submessages (sequence numbers, heartbeats, acknacks) encrypted; sensor streams get
#    them signed only, the payload is already encrypted and frames are the bulk of the traffic.
cat > "$OUT/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>$DOMAIN_MIN</min><max>$DOMAIN_MAX</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
$(for expr in '*/ground/*' '*/control/*' 'edgeflight/heartbeat' 'rt/edgeflight/heartbeat' 'edgeflight/node_info' 'rt/edgeflight/node_info' '*'; do
  meta=ENCRYPT
  [[ "$expr" == '*' ]] && meta=SIGN
  cat <<RULE
        <topic_rule>
          <topic_expression>$expr</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$meta</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
RULE
done)
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$OUT/governance.xml" "$OUT/governance.p7s"

# Roles. Topic patterns are fnmatch expressions; '*' also matches '/', so '*/hw/*' is every
# vehicle's hardware topics, under ROS 2 names too (rt/pocket1/hw/imu, processes run with --ros2);
# the heartbeat and the node info, not vehicle-prefixed, are listed under both names.
#  air: the three processes on the vehicle (hw_bridge, edgeflow_service, controller_service)
#  ground: the operator's console, the only writer of references and commands
#  recorder: efctl record; reads everything, writes nothing
#  viewer: efctl echo / hz / topics; reads everything, writes nothing (not even a heartbeat: the
#          console's fleet view trusts heartbeats, a viewer must not be able to fake a node)
AIR_PUB='*/hw/* */edgeflow/* */control/* edgeflight/heartbeat rt/edgeflight/heartbeat edgeflight/node_info rt/edgeflight/node_info'
AIR_SUB='*/hw/* */edgeflow/* */control/* */ground/*'
GROUND_PUB='*/ground/velocity_reference */ground/command edgeflight/heartbeat rt/edgeflight/heartbeat edgeflight/node_info rt/edgeflight/node_info'
ALL='*'

for role in air ground recorder viewer; do
  issue "$role" "$role" identity_ca "$NOW_START" "$NOW_END"
done
permissions air "$AIR_PUB" "$AIR_SUB"
permissions ground "$GROUND_PUB" "$ALL"
permissions recorder "" "$ALL"
permissions viewer "" "$ALL"

if [[ $TEST_IDS == 1 ]]; then
  # Expired: a genuine identity whose validity ended yesterday.
  issue expired expired identity_ca "$(utc '-30 days')" "$(utc '-1 day')"
  permissions expired "$AIR_PUB" "$AIR_SUB"
  # Rogue: an impostor "air" (the same subject, the genuine air permissions) whose certificate
  # comes from a CA nobody else trusts. It gets a tree of its own whose identity CA is that CA,
  # so its participant starts and the refusal is the peers' (--security OUTDIR/rogue/air).
  make_ca rogue_ca "EdgeFlight Identity CA"
  ROGUE="$OUT/rogue"
  mkdir -p "$ROGUE/air"
  cp "$CA/rogue_ca.cert.pem" "$ROGUE/identity_ca.cert.pem"
  cp "$OUT/permissions_ca.cert.pem" "$OUT/governance.p7s" "$ROGUE/"
  issue rogue/air air rogue_ca "$NOW_START" "$NOW_END"
  cp "$OUT/air/permissions.p7s" "$ROGUE/air/permissions.p7s"
fi

echo "make-pki.sh: PKI in $OUT (roles: air ground recorder viewer$([[ $TEST_IDS == 1 ]] && echo '; for tests: expired, rogue/air'))"
