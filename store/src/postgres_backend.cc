// PostgreSQL backend (libpq): the shared store. Writers serialize on one
// transaction-scoped advisory lock taken before they read the state they will
// modify (no lost updates); a killed client's transaction is rolled back by the
// server, so the previous map stays intact.
#include <libpq-fe.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "peeploc/core/text.h"
#include "sql.h"

namespace peeploc::store::internal {
namespace {

// Type OIDs of pg_type (stable since PostgreSQL 7).
constexpr Oid kBoolOid = 16, kByteaOid = 17, kInt8Oid = 20, kInt2Oid = 21, kInt4Oid = 23,
              kFloat4Oid = 700, kFloat8Oid = 701, kNumericOid = 1700;
constexpr int64_t kWriteLockKey = 0x706565706c6f63;  // "peeploc"

std::string Translate(std::string_view sql) {
  std::string out;
  out.reserve(sql.size() + 16);
  int k = 0;
  for (const char ch : sql) {
    if (ch == '?') {
      out += '$';
      out += std::to_string(++k);
    } else {
      out += ch;
    }
  }
  return out;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return 0;
}

class PostgresConnection final : public SqlConnection {
 public:
  explicit PostgresConnection(PGconn* conn) : conn_(conn) {}
  ~PostgresConnection() override { PQfinish(conn_); }

  Status Exec(std::string_view sql, std::span<const SqlValue> params) override {
    auto r = Run(sql, params, false);
    if (!r.ok()) return r.error();
    return Status::Ok();
  }
  Result<std::vector<SqlRow>> Query(std::string_view sql,
                                    std::span<const SqlValue> params) override {
    return Run(sql, params, true);
  }
  Status BeginWrite() override {
    if (Status s = Exec("BEGIN", {}); !s.ok()) return s;
    const SqlValue key = kWriteLockKey;
    return Exec("SELECT pg_advisory_xact_lock(?)", std::span<const SqlValue>(&key, 1));
  }
  Status BeginRead() override { return Exec("BEGIN ISOLATION LEVEL REPEATABLE READ", {}); }
  Status Commit() override { return Exec("COMMIT", {}); }
  void Rollback() override {
    if (PQtransactionStatus(conn_) != PQTRANS_IDLE) (void)Exec("ROLLBACK", {});
  }
  const char* BlobType() const override { return "BYTEA"; }
  const char* Name() const override { return "postgresql"; }

 private:
  Result<std::vector<SqlRow>> Run(std::string_view sql, std::span<const SqlValue> params,
                                  bool collect) {
    const std::string text = Translate(sql);
    std::vector<std::string> storage(params.size());
    std::vector<const char*> values(params.size(), nullptr);
    std::vector<int> lengths(params.size(), 0), formats(params.size(), 0);
    std::vector<Oid> types(params.size(), 0);
    for (size_t i = 0; i < params.size(); ++i) {
      const SqlValue& v = params[i];
      if (std::holds_alternative<std::monostate>(v)) continue;
      if (const auto* n = std::get_if<int64_t>(&v)) {
        storage[i] = std::to_string(*n);
        types[i] = kInt8Oid;
      } else if (const auto* d = std::get_if<double>(&v)) {
        storage[i] = FormatNumber(*d);  // reads back (float8in) to the same double
        types[i] = kFloat8Oid;
      } else if (const auto* s = std::get_if<std::string>(&v)) {
        storage[i] = *s;
      } else {
        const auto& b = std::get<Blob>(v).bytes;
        values[i] = reinterpret_cast<const char*>(b.data());
        lengths[i] = static_cast<int>(b.size());
        formats[i] = 1;
        types[i] = kByteaOid;
        continue;
      }
      values[i] = storage[i].c_str();
    }
    PGresult* res = PQexecParams(conn_, text.c_str(), static_cast<int>(params.size()),
                                 types.data(), values.data(), lengths.data(), formats.data(), 0);
    struct Clear {
      PGresult* r;
      ~Clear() { PQclear(r); }
    } clear{res};
    const ExecStatusType st = PQresultStatus(res);
    if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) {
      std::string msg = PQresultErrorMessage(res);
      while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
      return SqlError("postgresql", PQdb(conn_) ? PQdb(conn_) : "",
                      msg + " (in: " + std::string(sql.substr(0, 80)) + ")");
    }
    std::vector<SqlRow> rows;
    if (!collect || st != PGRES_TUPLES_OK) return rows;
    const int nrows = PQntuples(res), ncols = PQnfields(res);
    rows.reserve(static_cast<size_t>(nrows));
    for (int r = 0; r < nrows; ++r) {
      SqlRow row(static_cast<size_t>(ncols));
      for (int c = 0; c < ncols; ++c) {
        if (PQgetisnull(res, r, c)) continue;
        const char* s = PQgetvalue(res, r, c);
        switch (PQftype(res, c)) {
          case kInt2Oid:
          case kInt4Oid:
          case kInt8Oid: row[c] = static_cast<int64_t>(std::strtoll(s, nullptr, 10)); break;
          case kBoolOid: row[c] = static_cast<int64_t>(s[0] == 't'); break;
          case kFloat4Oid:
          case kFloat8Oid:
          case kNumericOid: row[c] = std::strtod(s, nullptr); break;
          case kByteaOid: {  // hex output format: \x0a1b...
            Blob b;
            const size_t len = static_cast<size_t>(PQgetlength(res, r, c));
            if (len >= 2 && s[0] == '\\' && s[1] == 'x') {
              b.bytes.resize((len - 2) / 2);
              for (size_t k = 0; k < b.bytes.size(); ++k) {
                b.bytes[k] = static_cast<uint8_t>(HexDigit(s[2 + 2 * k]) * 16 +
                                                  HexDigit(s[3 + 2 * k]));
              }
            }
            row[c] = std::move(b);
            break;
          }
          default: row[c] = std::string(s, static_cast<size_t>(PQgetlength(res, r, c)));
        }
      }
      rows.push_back(std::move(row));
    }
    return rows;
  }

  PGconn* conn_;
};

void IgnoreNotice(void*, const char*) {}

}  // namespace

Result<std::unique_ptr<SqlConnection>> OpenPostgres(const std::string& uri) {
  PGconn* conn = PQconnectdb(uri.c_str());
  if (conn == nullptr || PQstatus(conn) != CONNECTION_OK) {
    std::string msg = conn ? PQerrorMessage(conn) : "out of memory";
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    PQfinish(conn);
    return SqlError("postgresql", uri, "cannot connect: " + msg);
  }
  PQsetNoticeProcessor(conn, IgnoreNotice, nullptr);  // "relation exists, skipping"
  auto c = std::make_unique<PostgresConnection>(conn);
  // Shortest exact text for float8 (the default since PostgreSQL 12; set it for older servers).
  if (Status s = c->Exec("SET extra_float_digits = 3", {}); !s.ok()) return s.error();
  if (Status s = c->Exec("SET bytea_output = 'hex'", {}); !s.ok()) return s.error();
  return std::unique_ptr<SqlConnection>(std::move(c));
}

}  // namespace peeploc::store::internal
