/* The standalone closed loop's periods in C: the plant and the board firmware's servo.
 *
 * Each 1 ms period: the servo senses the plant's encoders, switches and gyro
 * (lls_servo_sense), commands the joints (lls_servo_command), the plant steps.
 * The host's planner is Python and is called only where the loop stops: at the
 * events a period completes (touch-downs, lift-offs), at a period the caller
 * asks for (a plan hand-over due, a speed step, a push), when the gyro needs a
 * new block of noise, and every check_every periods (the caller's fall checks).
 */
#ifndef LLS_PLANT_CLOSED_LOOP_H
#define LLS_PLANT_CLOSED_LOOP_H

#include <stdint.h>

#include "lls_fw/servo.h"
#include "lls_plant/plant.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Why lls_loop_run returned. */
typedef enum {
    LLS_LOOP_STOP = 0,     /* the stop period or time is reached: no period begun */
    LLS_LOOP_EVENTS = 1,   /* a period is begun and has events: the host answers, then lls_loop_finish */
    LLS_LOOP_GYRO = 2,     /* the gyro needs a new error block: no period begun */
    LLS_LOOP_CHECK = 3     /* a period ended after which period % check_every == check_phase */
} lls_loop_status;

typedef struct {
    lls_plant *plant;
    lls_servo *servo;
    int64_t period;                    /* periods finished */
    uint8_t begun;                     /* a period is sensed and not yet stepped */
    double begun_time;                 /* its time [s] */
    uint32_t n_events;
    lls_leg_event events[LLS_NUM_SIDES];
} lls_loop;

void lls_loop_init(lls_loop *loop, lls_plant *plant, lls_servo *servo, int64_t period);

/* Sense one period: LLS_LOOP_GYRO (nothing done) or LLS_LOOP_EVENTS with n_events >= 0 set. */
lls_loop_status lls_loop_begin(lls_loop *loop);

/* Command and step the begun period. */
void lls_loop_finish(lls_loop *loop);

/* Whole periods until one of lls_loop_status (see there): before a period when period >= stop_period
 * or the time >= stop_time [s]; check_every >= 1, 0 <= check_phase < check_every. */
lls_loop_status lls_loop_run(lls_loop *loop, int64_t stop_period, double stop_time, int64_t check_every,
                             int64_t check_phase);

#ifdef __cplusplus
}
#endif
#endif
