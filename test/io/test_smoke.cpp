#include <catch2/catch.hpp>
#include <hexflow/IO/read_hex_mesh.h>
TEST_CASE("io: smoke") { hexflow::Hex_mesh_data m; auto r = hexflow::read_hex_mesh("/nonexistent.vtk", m); CHECK(r.status == hexflow::Status::io_error); }
