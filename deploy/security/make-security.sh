#!/usr/bin/env bash
# Makes everything DDS Security needs for the stack, with openssl, into OUT_DIR:
#   ca/ca.key, ca/ca.pem              the project CA (identity CA and permissions CA in one)
#   governance.xml, governance.p7s    domain rules: authenticated and access-controlled join only,
#                                     discovery, liveliness and every topic's submessages and data
#                                     encrypted (submessages: --metadata-protection)
#   identities/NAME/key.pem, cert.pem one identity per row of topics-per-service, signed by the CA
#   identities/NAME/permissions.xml, permissions.p7s
#                                     that row's grants (publish / subscribe), default DENY, signed
#   identities/NAME/security.xml      Cyclone DDS config fragment for that identity (host paths),
#                                     appended to the loopback config in CYCLONEDDS_URI
#   identities/NAME/security-compose.xml  the same with the paths the containers see
#   docker-compose.secure.yml         compose override: each service its identity (see docs/security.md)
#
# Idempotent: an existing CA and existing identity keys are kept (a certificate is only issued
# again when it no longer verifies against the CA or expires within 30 days); governance and
# permissions are rebuilt from the table on every run, so they always match it.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
table="$here/topics-per-service"
compose="$here/../docker-compose.yml"
domains="0-230"
container_dir="/opt/datethin/security"
plugin_dir=""
days=3650
metadata_protection="ENCRYPT"

usage() {
  cat <<EOF
usage: make-security.sh [options] OUT_DIR

Makes a CA, one identity per row of deploy/security/topics-per-service, the signed governance and
the signed least-privilege permissions, the per-identity Cyclone DDS config fragments and a compose
override, into OUT_DIR (created if needed; kept keys are reused).

options:
  --table FILE          topic grants per identity (default: $table)
  --compose FILE        compose file whose every service must have an identity (default: deploy/docker-compose.yml)
  --domains MIN-MAX     DDS domain ids the governance and permissions cover (default: $domains)
  --container-dir DIR   where the containers see OUT_DIR (default: $container_dir)
  --plugin-dir DIR      folder of libdds_security_{auth,ac,crypto}.so (default: Debian's libddsc0debian)
  --days N              validity of the CA, the certificates and the permissions (default: $days)
  --metadata-protection ENCRYPT|SIGN|NONE
                        protection of the RTPS submessages of every topic (default: $metadata_protection);
                        payloads are always encrypted, see docs/security.md for the cost
  -h, --help            this text
EOF
}

die() { echo "make-security: $*" >&2; exit 2; }

out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --table) table="${2:?--table needs a file}"; shift 2 ;;
    --compose) compose="${2:?--compose needs a file}"; shift 2 ;;
    --domains) domains="${2:?--domains needs MIN-MAX}"; shift 2 ;;
    --container-dir) container_dir="${2:?--container-dir needs a folder}"; shift 2 ;;
    --plugin-dir) plugin_dir="${2:?--plugin-dir needs a folder}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --metadata-protection) metadata_protection="${2:?--metadata-protection needs ENCRYPT, SIGN or NONE}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) usage >&2; die "unknown option $1" ;;
    *) [ -z "$out" ] || die "only one OUT_DIR, got '$out' and '$1'"; out="$1"; shift ;;
  esac
done
[ -n "$out" ] || { usage >&2; die "OUT_DIR missing"; }
command -v openssl >/dev/null || die "openssl not found (deploy/install-deps.sh installs it)"
[ -r "$table" ] || die "cannot read the grants table $table"
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || die "--domains '$domains' is not MIN-MAX"
domain_min="${BASH_REMATCH[1]}"
domain_max="${BASH_REMATCH[2]}"
[[ "$days" =~ ^[1-9][0-9]*$ ]] || die "--days '$days' is not a positive number"
[[ "$metadata_protection" =~ ^(ENCRYPT|SIGN|NONE)$ ]] || die "--metadata-protection '$metadata_protection' is not ENCRYPT, SIGN or NONE"

if [ -z "$plugin_dir" ]; then
  for d in "/usr/lib/$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo none)/libddsc0debian" \
           /usr/lib/*/libddsc0debian /usr/lib/libddsc0debian /usr/local/lib /usr/lib; do
    if [ -e "$d/libdds_security_auth.so" ]; then plugin_dir="$d"; break; fi
  done
  [ -n "$plugin_dir" ] || die "no libdds_security_auth.so found (package libddsc0debian); give --plugin-dir"
fi
for p in auth ac crypto; do
  [ -e "$plugin_dir/libdds_security_$p.so" ] || die "$plugin_dir/libdds_security_$p.so is missing"
done

# ---- the grants table ------------------------------------------------------------------------
declare -a names=()
declare -A pubs=() subs=() parts=()
while read -r name pub sub partitions extra; do
  [ -z "$name" ] || [ "${name:0:1}" = "#" ] && continue
  [ -n "$sub" ] && [ -z "${extra:-}" ] || die "$table: row '$name' needs: identity publishes subscribes [partitions]"
  [[ "$name" =~ ^[a-z][a-z0-9-]*$ ]] || die "$table: identity '$name' is not a lower-case name"
  [ -z "${pubs[$name]+x}" ] || die "$table: identity '$name' listed twice"
  names+=("$name")
  pubs[$name]="$pub"
  subs[$name]="$sub"
  parts[$name]="${partitions:-}"
done < "$table"
[ ${#names[@]} -gt 0 ] || die "$table: no identities"

# Every service of the compose file must have an identity (the service list stays in one place).
if [ -r "$compose" ]; then
  while read -r svc; do
    [ -n "${pubs[$svc]+x}" ] || die "$compose: service '$svc' has no row in $table"
  done < <(awk '/^services:/{in_s=1; next} in_s && /^[^ #]/{in_s=0} in_s && /^  [A-Za-z0-9_.-]+:[ ]*$/{sub(/^  /,""); sub(/:.*/,""); print}' "$compose")
else
  die "cannot read the compose file $compose"
fi

mkdir -p "$out/ca" "$out/identities"
out="$(cd "$out" && pwd)"
umask 077

# ---- CA ---------------------------------------------------------------------------------------
ca_key="$out/ca/ca.key"
ca_cert="$out/ca/ca.pem"
if [ ! -s "$ca_key" ] || [ ! -s "$ca_cert" ] || ! openssl x509 -in "$ca_cert" -noout -checkend 2592000 >/dev/null 2>&1; then
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$ca_key" 2>/dev/null
  openssl req -x509 -new -key "$ca_key" -sha256 -days "$days" -subj "/O=datethin/CN=datethin CA" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$ca_cert" 2>/dev/null
  echo "make-security: new CA $ca_cert"
fi

sign() {  # S/MIME (detached, text) signature of $1 by the CA into $2
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ca_cert" -inkey "$ca_key"
}

stamp() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }
not_before="$(stamp '1 day ago')"
not_after="$(stamp "$days days")"
domain_xml="<domains><id_range><min>$domain_min</min><max>$domain_max</max></id_range></domains>"

# ---- governance -------------------------------------------------------------------------------
cat > "$out/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by deploy/security/make-security.sh: authenticated, access-controlled, encrypted. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domain_xml
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$metadata_protection</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$out/governance.xml" "$out/governance.p7s"

names_xml() {  # element, comma list -> <element>name</element>...
  local element="$1" list="$2" t
  IFS=',' read -ra items <<< "$list"
  for t in "${items[@]}"; do
    [[ "$t" =~ ^[A-Za-z0-9_*?.-]+$ ]] || die "$table: '$t' is not a $element name or pattern"
    printf '<%s>%s</%s>' "$element" "$t" "$element"
  done
}

criteria_xml() {  # kind (publish|subscribe), topics, partitions (empty: the default partition only)
  printf '<%s><topics>%s</topics>' "$1" "$(names_xml topic "$2")"
  [ -z "$3" ] || printf '<partitions>%s</partitions>' "$(names_xml partition "$3")"
  printf '</%s>' "$1"
}

fragment() {  # identity, folder the process sees OUT_DIR as -> Cyclone config fragment
  local name="$1" base="$2"
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- DDS Security for identity '$name', generated by deploy/security/make-security.sh.
     Append to the loopback config: CYCLONEDDS_URI=file://.../cyclonedds-loopback.xml,file://<this file> -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="$plugin_dir/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:$base/ca/ca.pem</IdentityCA>
        <IdentityCertificate>file:$base/identities/$name/cert.pem</IdentityCertificate>
        <PrivateKey>file:$base/identities/$name/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="$plugin_dir/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:$base/ca/ca.pem</PermissionsCA>
        <Governance>file:$base/governance.p7s</Governance>
        <Permissions>file:$base/identities/$name/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="$plugin_dir/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
EOF
}

# ---- identities, permissions, fragments ---------------------------------------------------------
for name in "${names[@]}"; do
  dir="$out/identities/$name"
  mkdir -p "$dir"
  key="$dir/key.pem"
  cert="$dir/cert.pem"
  subject="/O=datethin/CN=$name"
  if [ ! -s "$key" ]; then
    openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$key" 2>/dev/null
    rm -f "$cert"
  fi
  if [ ! -s "$cert" ] || ! openssl verify -CAfile "$ca_cert" "$cert" >/dev/null 2>&1 ||
     ! openssl x509 -in "$cert" -noout -checkend 2592000 >/dev/null 2>&1 ||
     [ "$(openssl x509 -in "$cert" -noout -pubkey)" != "$(openssl pkey -in "$key" -pubout)" ]; then
    openssl req -new -key "$key" -subj "$subject" -out "$dir/cert.csr" 2>/dev/null
    openssl x509 -req -in "$dir/cert.csr" -CA "$ca_cert" -CAkey "$ca_key" -CAcreateserial -sha256 \
      -days "$days" -extfile <(printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n') \
      -out "$cert" 2>/dev/null
    rm -f "$dir/cert.csr"
  fi

  cat > "$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by deploy/security/make-security.sh from topics-per-service: identity '$name'. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,O=datethin</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        $domain_xml
        $(criteria_xml publish "${pubs[$name]}" "${parts[$name]}")
        $(criteria_xml subscribe "${subs[$name]}" "${parts[$name]}")
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
  fragment "$name" "$out" > "$dir/security.xml"
  fragment "$name" "$container_dir" > "$dir/security-compose.xml"
done
chmod 644 "$ca_cert" "$out"/governance.* "$out"/identities/*/{cert.pem,permissions.*,security*.xml}
chmod 755 "$out" "$out/ca" "$out/identities" "$out"/identities/*
rm -f "$out/ca/ca.srl"

# ---- compose override: each compose service its identity ----------------------------------------
{
  echo "# Generated by deploy/security/make-security.sh: run the stack with DDS Security:"
  echo "#   docker compose -f deploy/docker-compose.yml -f $out/docker-compose.secure.yml up"
  echo "# Each service gets its own identity; OUT_DIR is mounted read-only at $container_dir."
  echo "services:"
  awk '/^services:/{in_s=1; next} in_s && /^[^ #]/{in_s=0} in_s && /^  [A-Za-z0-9_.-]+:[ ]*$/{sub(/^  /,""); sub(/:.*/,""); print}' "$compose" |
  while read -r svc; do
    echo "  $svc:"
    echo "    environment:"
    echo "      CYCLONEDDS_URI: file:///opt/datethin/deploy/cyclonedds-loopback.xml,file://$container_dir/identities/$svc/security-compose.xml"
    echo "    volumes:"
    echo "      - $out:$container_dir:ro"
  done
} > "$out/docker-compose.secure.yml"
chmod 644 "$out/docker-compose.secure.yml"

echo "make-security: ${#names[@]} identities (${names[*]}) in $out"
