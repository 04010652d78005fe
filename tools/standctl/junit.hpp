#pragma once
// JUnit XML for CI from a session's result (`standctl result ID --junit FILE`): one test case
// per judged parameter (record.json "parameters": triad, parameter, value, sigma, limit,
// pass — written by session/session_result.cpp), classname "calstand.<triad>", name the
// parameter ("bias.x", "nonorthogonality.xy"). A parameter over its limit is a <failure
// type="limit">, one the plan could not estimate a <failure type="unobservable">. A plan
// without limits has no parameters; the session's outcome is then the one test case.
// A session without a result (failed, aborted, not finished) gives one test case with an
// <error> carrying the state and reason, so CI shows why.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace calstand::standctl {

// `result`: the body of GET /v1/sessions/{id}/result (result.json plus "record").
std::string junit_from_result(std::string_view session_id, const nlohmann::json& result);

// `session`: the body of GET /v1/sessions/{id} of a session that has no result.
std::string junit_from_session_error(std::string_view session_id, const nlohmann::json& session,
                                     std::string_view reason);

}  // namespace calstand::standctl
