# Sourced by the shell test suites: claim_test_domain sets DOMAIN to a DDS domain id no other test
# holds, by the topic tests' lock files (tests/integration/kit: /tmp/datethin-test-domains/ID.lock,
# ids 100..229), and keeps the lock on file descriptor 9 until the shell exits. Returns 1 when
# every id is taken.
claim_test_domain() {
  mkdir -p /tmp/datethin-test-domains
  DOMAIN=""
  local id
  for id in $(seq 100 229); do
    exec 9>"/tmp/datethin-test-domains/$id.lock"
    if flock -n 9; then DOMAIN=$id; return 0; fi
    exec 9>&-
  done
  return 1
}
