/* ----------------------------------------------------------------------
   liggghts-tribo: Debian's LIGGGHTS 3.8 with the tribodem styles registered.
   Same command line as `liggghts` (e.g. `liggghts-tribo -in in.deck`).

   stdout is line-buffered: Error::one calls MPI_Abort without flushing, and
   the error text would otherwise be lost when stdout is redirected.
------------------------------------------------------------------------- */

#include <mpi.h>

#include <csignal>
#include <cstdio>
#include <cstring>

#include "input.h"
#include "lammps.h"
#include "signal_handling.h"
#include "tribo_register.h"

using namespace LAMMPS_NS;

int main(int argc, char **argv)
{
  std::setvbuf(stdout, NULL, _IOLBF, 0);

  // the same signal handling as LIGGGHTS' own main(): a clean stop on SIGINT/SIGTERM
  struct sigaction int_action, usr1_action;
  std::memset(&int_action, 0, sizeof(int_action));
  std::memset(&usr1_action, 0, sizeof(usr1_action));
  int_action.sa_handler = SignalHandler::int_handler;
  sigaction(SIGINT, &int_action, NULL);
  sigaction(SIGTERM, &int_action, NULL);
  usr1_action.sa_handler = SignalHandler::usr1_handler;
  sigaction(SIGUSR1, &usr1_action, NULL);

  MPI_Init(&argc, &argv);
  LAMMPS *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  if (tribodem_register(lmp) != 0) {
    std::fprintf(stderr, "liggghts-tribo: registering fix tribocharge failed\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}
