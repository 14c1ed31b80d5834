/* tribodem: C entry point of libliggghts_tribo.so.
   tribodem_register(lmp) adds `fix tribocharge` to the LAMMPS/LIGGGHTS instance
   `lmp` (a LAMMPS_NS::LAMMPS *, e.g. the handle of lammps_open_no_mpi); returns 0. */

#ifndef TRIBO_REGISTER_H
#define TRIBO_REGISTER_H

#ifdef __cplusplus
extern "C" {
#endif

int tribodem_register(void *lmp);

#ifdef __cplusplus
}
#endif

#endif
