# deploy/security/make-security.sh checked with openssl (signatures, certificates, grants, idempotence).
add_test(NAME MakeSecurity.SignedVerifiedIdempotentAndMatchesTheTable
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_security_test.sh)
set_tests_properties(MakeSecurity.SignedVerifiedIdempotentAndMatchesTheTable PROPERTIES LABELS unit TIMEOUT 120)
