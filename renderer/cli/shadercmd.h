// penumbra shader FILE.sl ...: compiles shading-language sources and reports, or with --info
// prints each shader's type, name and parameters (as sloinfo and aqsltell do).
#pragma once

namespace penumbra {

int shaderCommand(int argc, char **argv);

}  // namespace penumbra
