// The whole chain on real topics: the six services (recorder, sensor-fusion, meta-mapper,
// tdmp-planner, arm-sim on a 20x SimClock, bunch-generator) on a leased loopback domain push a
// small mixed batch end to end; kit/chain.hpp checks that every bunch id ends in exactly one
// TaskOutcome and that the outcomes agree with the offline library path for the same seed. The
// same check runs with the services split over network namespaces in tests/netns.
#include "chain.hpp"

#include <gtest/gtest.h>

using namespace datethin::testkit;

TEST(MainJobChain, EveryBunchEndsOnceAndOutcomesAgreeWithTheOfflineLibraryPath) {
  DomainLease lease;
  const ChainRun run = prepare_chain("datethin-main-job-tests", lease.id());
  ASSERT_FALSE(HasFailure());
  ASSERT_NO_FATAL_FAILURE(run_chain(run));
  check_chain(run);
}
