/* The closed loop's periods (closed_loop.h). */
#include "lls_plant/closed_loop.h"

void lls_loop_init(lls_loop *loop, lls_plant *plant, lls_servo *servo, int64_t period)
{
    loop->plant = plant;
    loop->servo = servo;
    loop->period = period;
    loop->begun = 0u;
    loop->begun_time = 0.0;
    loop->n_events = 0u;
}

lls_loop_status lls_loop_begin(lls_loop *loop)
{
    lls_servo_input input;
    if (!lls_plant_servo_input(loop->plant, &input)) {
        return LLS_LOOP_GYRO;
    }
    loop->n_events = lls_servo_sense(loop->servo, &input, loop->events);
    loop->begun = 1u;
    loop->begun_time = input.time;
    return LLS_LOOP_EVENTS;
}

void lls_loop_finish(lls_loop *loop)
{
    lls_plant *plant = loop->plant;
    lls_servo_command(loop->servo, loop->begun_time, plant->setpoint);
    for (int i = 0; i < LLS_PLANT_JOINTS; ++i) {
        plant->setpoint_time[i] = loop->begun_time;
    }
    lls_plant_step(plant);
    loop->period += 1;
    loop->begun = 0u;
}

lls_loop_status lls_loop_run(lls_loop *loop, int64_t stop_period, double stop_time, int64_t check_every,
                             int64_t check_phase)
{
    for (;;) {
        lls_loop_status status;
        if (loop->period >= stop_period || loop->plant->d->time >= stop_time) {
            return LLS_LOOP_STOP;
        }
        status = lls_loop_begin(loop);
        if (status != LLS_LOOP_EVENTS || loop->n_events > 0u) {
            return status;
        }
        lls_loop_finish(loop);
        if (loop->period % check_every == check_phase) {
            return LLS_LOOP_CHECK;
        }
    }
}

uint32_t lls_plant_abi_size(uint32_t which)
{
    switch (which) {
    case 0u: return (uint32_t)sizeof(lls_plant_config);
    case 1u: return (uint32_t)sizeof(lls_plant);
    case 2u: return (uint32_t)sizeof(lls_stance_transition);
    case 3u: return (uint32_t)sizeof(lls_loop);
    default: return 0u;
    }
}
