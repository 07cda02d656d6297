#!/usr/bin/env bash
# deploy/security/make-security.sh, checked with openssl: every certificate verifies against the CA
# and names its identity; governance and every permissions document carry a valid S/MIME signature
# by the CA; permissions say exactly the table's grants; keys are private; a second run keeps the
# CA and the keys (idempotent) and still verifies; a compose service without a row is refused.
set -euo pipefail
root="$(cd "$(dirname "$0")/../../.." && pwd)"
script="$root/deploy/security/make-security.sh"
table="$root/deploy/security/topics-per-service"
out="$(mktemp -d /tmp/datethin-make-security-test.XXXXXX)"
trap 'rm -rf "$out"' EXIT
failures=0
check() {  # description, command...
  local what="$1"; shift
  if "$@" >/dev/null 2>&1; then echo "ok   $what"; else echo "FAIL $what"; failures=$((failures + 1)); fi
}

topics_xml() {  # comma list -> <topic>..</topic>..., no globbing of "*"
  local t
  IFS=',' read -ra items <<< "$1"
  for t in "${items[@]}"; do printf '<topic>%s</topic>' "$t"; done
}

bash "$script" "$out/sec" >/dev/null
sec="$out/sec"
ca="$sec/ca/ca.pem"
check "governance signed by the CA" openssl smime -verify -text -in "$sec/governance.p7s" -CAfile "$ca" -out "$out/gov.txt"
check "signed governance is governance.xml" cmp -s <(tr -d '\r' < "$out/gov.txt") "$sec/governance.xml"
check "no unauthenticated participants" grep -q "<allow_unauthenticated_participants>false<" "$sec/governance.xml"
check "CA key private" test "$(stat -c %a "$sec/ca/ca.key")" = 600

rows=0
while read -r name pub sub _; do
  [ -z "$name" ] || [ "${name:0:1}" = "#" ] && continue
  rows=$((rows + 1))
  d="$sec/identities/$name"
  check "$name: certificate signed by the CA" openssl verify -CAfile "$ca" "$d/cert.pem"
  check "$name: certificate names CN=$name" bash -c "openssl x509 -in '$d/cert.pem' -noout -subject | grep -q 'CN *= *$name\$'"
  check "$name: key matches certificate" test "$(openssl x509 -in "$d/cert.pem" -noout -pubkey)" = "$(openssl pkey -in "$d/key.pem" -pubout)"
  check "$name: key private" test "$(stat -c %a "$d/key.pem")" = 600
  check "$name: permissions signed by the CA" openssl smime -verify -text -in "$d/permissions.p7s" -CAfile "$ca" -out "$out/$name.txt"
  expected_pub="<publish><topics>$(topics_xml "$pub")</topics></publish>"
  expected_sub="<subscribe><topics>$(topics_xml "$sub")</topics></subscribe>"
  check "$name: publishes exactly $pub" grep -qF "$expected_pub" "$out/$name.txt"
  check "$name: subscribes exactly $sub" grep -qF "$expected_sub" "$out/$name.txt"
  check "$name: default DENY" grep -q "<default>DENY</default>" "$out/$name.txt"
  check "$name: fragment names its certificate" grep -qF "file:$sec/identities/$name/cert.pem" "$d/security.xml"
done < "$table"
check "one identity per row ($rows)" test "$(ls "$sec/identities" | wc -l)" = "$rows"

sums_before="$(sha256sum "$sec/ca/ca.key" "$sec/ca/ca.pem" "$sec"/identities/*/key.pem "$sec"/identities/*/cert.pem)"
bash "$script" "$sec" >/dev/null
check "second run keeps CA, keys and certificates" test "$sums_before" = "$(sha256sum "$sec/ca/ca.key" "$sec/ca/ca.pem" "$sec"/identities/*/key.pem "$sec"/identities/*/cert.pem)"
check "second run: permissions still signed by the CA" openssl smime -verify -text -in "$sec/identities/recorder/permissions.p7s" -CAfile "$ca" -out /dev/null

grep -v '^arm-sim ' "$table" > "$out/short-table"
check "a compose service without a row is refused" bash -c "! bash '$script' --table '$out/short-table' '$out/other' 2>'$out/err' && grep -q \"service 'arm-sim' has no row\" '$out/err'"

echo "$((failures == 0 ? 1 : 0)) passed, $((failures > 0 ? 1 : 0)) failed ($failures checks failed)"
[ "$failures" -eq 0 ]
