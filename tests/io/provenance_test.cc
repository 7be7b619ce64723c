// io::WriteProvenance / ReadProvenance (io/provenance.h): the one writer and
// reader of the provenance attributes of results.h5 and sweep.h5.
#include "peeploc/io/provenance.h"

#include <gtest/gtest.h>

#include <string>

#include "common/temp_dir.h"

namespace peeploc::io {
namespace {

class ProvenanceH5Test : public peeploc::testing::TempDirTest {};

TEST_F(ProvenanceH5Test, RoundTripsAndOlderFilesReadEmpty) {
  const Provenance written{"1.2.3", "0123abcd-dirty", "peeploc run 'a b.yaml' -o r.h5"};
  {
    auto w = H5Writer::Create(Path("p.h5"));
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(WriteProvenance(w.value(), "/", written).ok());
    ASSERT_TRUE(w->CreateGroup("/old").ok());  // as a file from before provenance
    ASSERT_TRUE(w->CreateGroup("/partial").ok());
    ASSERT_TRUE(w->SetStringAttribute("/partial", "software_version", "1.2.3").ok());
    ASSERT_TRUE(w->Commit().ok());
  }
  auto r = H5Reader::Open(Path("p.h5"));
  ASSERT_TRUE(r.ok());
  // The three attributes under their names, read back exactly.
  EXPECT_EQ(r->ReadStringAttribute("/", "software_version").value(), "1.2.3");
  EXPECT_EQ(r->ReadStringAttribute("/", "git_commit").value(), "0123abcd-dirty");
  EXPECT_EQ(r->ReadStringAttribute("/", "command_line").value(), "peeploc run 'a b.yaml' -o r.h5");
  auto back = ReadProvenance(r.value(), "/");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->software_version, written.software_version);
  EXPECT_EQ(back->git_commit, written.git_commit);
  EXPECT_EQ(back->command_line, written.command_line);
  auto old = ReadProvenance(r.value(), "/old");
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->software_version + old->git_commit + old->command_line, "");
  // One present without the others is a damaged file, named as such.
  auto partial = ReadProvenance(r.value(), "/partial");
  ASSERT_FALSE(partial.ok());
  EXPECT_EQ(partial.error().ToString(), Path("p.h5") + ": /partial: missing attribute git_commit");
}

}  // namespace
}  // namespace peeploc::io
