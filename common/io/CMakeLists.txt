find_package(OpenSSL REQUIRED)
add_library(gtos_io STATIC
  atomic_file.cc
  hash_manifest.cc
  json_file.cc
  npy.cc
  safe_path.cc
  sha256.cc
)
target_link_libraries(gtos_io PUBLIC gtos_core nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
