// The IDL texts compiled in at build time (generated header, see embed_idl.cmake).
#include "idl.h"
#include "stork_idl_files.h"

namespace stork::bag {

const IdlCatalog& IdlCatalog::Embedded() {
  static const IdlCatalog catalog(EmbeddedIdlFiles());
  return catalog;
}

}  // namespace stork::bag
