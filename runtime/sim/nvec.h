/* nvec.h: lean serial vector operations for IDA (nvec.c). */
#ifndef FM_SIM_NVEC_H
#define FM_SIM_NVEC_H

#include <nvector/nvector_serial.h>

/* Enable the fused operations of the serial vector v and replace the ones
 * IDA calls at every step by lean loops that give the same bits.  Clones
 * of v inherit them. */
void fm_nvec_lean(N_Vector v);

#endif
