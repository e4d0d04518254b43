// Admission of sessions by the compute they will need (server/admission.h).

#include "server/admission.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roomcat::server {
namespace {

TEST(AdmissionTest, WithoutAnEstimateABurstGetsTwoSessionsPerThread) {
  SessionAdmission a(2);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(a.Admit(35).ok()) << i;
  const Status refused = a.Admit(35);
  EXPECT_EQ(refused.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(refused.message().find("retry"), std::string::npos) << refused.message();
  EXPECT_TRUE(a.Admit(INFINITY).ok()) << "a session without a deadline is always admitted";
  EXPECT_EQ(a.admitted(), 5);
}

TEST(AdmissionTest, ASessionThatWouldEndAfterItsDeadlineIsRefusedWithAHint) {
  SessionAdmission a(2);
  ASSERT_TRUE(a.Admit(100).ok());
  a.Done(/*answered=*/true, /*compute_s=*/6.0);  // one session: 6 s of compute
  EXPECT_DOUBLE_EQ(a.mean_session_compute_s(), 6.0);
  // Each new one ends after (admitted + 1) * 6 / 2 s: 3, 6, ..., 33 s fit in 35 s.
  int admitted = 0;
  while (a.Admit(35).ok()) ++admitted;
  EXPECT_EQ(admitted, 11);
  const Status refused = a.Admit(35);
  EXPECT_EQ(refused.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(refused.message().find("would end in about 36 s, after its deadline in 35 s"),
            std::string::npos)
      << refused.message();
  EXPECT_NE(refused.message().find("retry in 1 s"), std::string::npos) << refused.message();
  // One finishing (unanswered: it does not move the estimate) makes room.
  a.Done(/*answered=*/false, 0.1);
  EXPECT_DOUBLE_EQ(a.mean_session_compute_s(), 6.0);
  EXPECT_TRUE(a.Admit(35).ok());
}

}  // namespace
}  // namespace roomcat::server
