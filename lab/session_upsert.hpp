#pragma once
// The write of one finished session into the lab database: its calstand_sessions row and its
// calstand_positions rows, from an outbox message (storage/lab_message.hpp), in one
// transaction. Idempotent: the row is upserted by id and the positions are replaced, so a
// message sent twice (the reply to the first COMMIT was lost, say) leaves the same rows as
// once. The JSON goes to the server as one parameter; PostgreSQL takes it apart
// (jsonb_to_recordset), so no value is ever spliced into SQL text.

#include <string>

#include "common/result.hpp"
#include "lab/pg_connection.hpp"

namespace calstand::lab {

Result<void> upsert_session(PgConnection& db, const std::string& message_json);

}  // namespace calstand::lab
