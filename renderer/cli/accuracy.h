// penumbra accuracy FILE.rib: the trade-off between time and error for the user's own scene.
#pragma once

namespace penumbra {

// argv holds what follows "accuracy"; `self` is argv[0] of the command (to find the plotter);
// returns the exit status.
int accuracyCommand(int argc, char **argv, const char *self);

}  // namespace penumbra
