/* The MuJoCo robot's 1 ms control period in C: the plant around mj_step.
 *
 * What RobotSim (lls_sim.mujoco_model.robot_sim) models per period, without Python:
 *   - the motor drives: each joint's impedance setpoint as MuJoCo's affine actuator
 *       force = (kp (q_des + qd_des age) + kd qd_des + tau_ff) - kp q - kd qd,
 *     clamped to the drive's envelope at the period's joint speed,
 *       i in [max(-I, (-V - k_e N w) / R), min(I, (V - k_e N w) / R)], tau = N eta k_t i;
 *   - the casters' regularised Coulomb friction (force and yaw torque) and any push;
 *   - the LLS stance switch: the stance foot is released when its spring force returns
 *     to zero (once it passed the arming force) and the other foot is pinned there;
 *   - the claws' grip: the pinned foot's constraint force against the grip force;
 *   - the sensors: quantised encoder angles, the foot switches, the gyro (its noise
 *     drawn in blocks by the caller: lls_plant_set_gyro_errors).
 * The model is built, reset and read for ground truth in Python; this code only
 * steps it. No allocation: the caller owns lls_plant and the gyro's error block.
 */
#ifndef LLS_PLANT_PLANT_H
#define LLS_PLANT_PLANT_H

#include <stdint.h>

#include <mujoco/mujoco.h>

#include "lls_fw/servo.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LLS_PLANT_JOINTS 4
#define LLS_PLANT_TRANSITIONS 64   /* stance transitions kept between two drains */
#define LLS_NO_STANCE (-1)

/* One joint's geared motor and drive, seen from the joint. */
typedef struct {
    double ratio;          /* gear reduction N */
    double torque_constant;   /* k_t [N m/A] (= k_e [V s/rad]) */
    double resistance;     /* terminal resistance R [ohm] */
    double voltage;        /* supply V [V] */
    double current;        /* current limit I [A] */
    double torque_gain;    /* N eta k_t [N m/A] */
} lls_drive;

/* Where things are in the model, and the plant's constants. */
typedef struct {
    int32_t qpos_adr[LLS_PLANT_JOINTS];   /* the four actuated joints, JOINT_NAMES order */
    int32_t dof_adr[LLS_PLANT_JOINTS];
    int32_t root_qpos_adr[3];              /* root x, y, yaw */
    int32_t root_dof_adr[3];
    int32_t pin_eq[2];                     /* each foot's connect equality (left, right) */
    int32_t foot_body[2];
    int32_t piston_qpos_adr[2];            /* each leg's spring deflection */
    int32_t damper_tendon[2];
    int32_t torso_body;
    int32_t substeps;                      /* physics steps per control period */
    uint8_t damper_on_stance_only;         /* the hip-to-foot damper acts on the stance leg only */
    double stiffness, damping;             /* leg spring [N/m], damper [N s/m] */
    double caster_force;                   /* Coulomb friction force [N] */
    double caster_speed_reg;               /* its regularisation speed [m/s] */
    double caster_yaw_torque;              /* Coulomb yaw torque [N m] */
    double on_time_age;                    /* a setpoint younger than this is on time [s] */
    double max_setpoint_age;               /* [s] */
    double arming_force, liftoff_force;    /* stance switch [N] */
    double grip_force;                     /* claws [N] */
    double encoder_resolution[LLS_PLANT_JOINTS];   /* [rad per count] at the joint */
    lls_drive drive[LLS_PLANT_JOINTS];
} lls_plant_config;

typedef struct {
    double time;
    uint8_t lifted, planted;
    double anchor[3];
} lls_stance_transition;

typedef struct {
    lls_plant_config config;
    mjModel *m;
    mjData *d;
    uint8_t motors_enabled;
    lls_joint_setpoint setpoint[LLS_PLANT_JOINTS];
    double setpoint_time[LLS_PLANT_JOINTS];    /* time of the sample each setpoint answers [s] */
    double push_force[2], push_torque, push_until;
    int32_t stance;                            /* the pinned foot, or LLS_NO_STANCE */
    uint8_t switch_armed;
    double grip_peak;                          /* largest in-plane pin force so far [N] */
    uint8_t grip_lost, grip_loss_side;
    double grip_loss_time, grip_loss_force;
    lls_stance_transition transitions[LLS_PLANT_TRANSITIONS];
    uint32_t n_transitions, transitions_dropped;
    uint8_t has_gyro;
    const double *gyro_errors;                 /* bias + noise, one per period (the caller's block) */
    uint32_t gyro_count, gyro_next;
    double gyro_time, gyro_value;              /* this period's reading (gyro_time NaN: none yet) */
} lls_plant;

/* Bind a plant to a model and its data (not owned) with its constants; idle, no stance. */
void lls_plant_init(lls_plant *plant, const lls_plant_config *config, mjModel *m, mjData *d, uint8_t has_gyro);

/* Clear the commands, pushes, transitions, claws and gyro reading (after mj_resetData). */
void lls_plant_reset(lls_plant *plant);

/* Pin side's foot where it is and release the other; the switch armed or not. */
void lls_plant_start_stance(lls_plant *plant, int32_t side, uint8_t armed);
/* Both feet free (no stance). */
void lls_plant_release_all(lls_plant *plant);

/* A new block of gyro errors [rad/s] (the caller keeps it alive until the next). */
void lls_plant_set_gyro_errors(lls_plant *plant, const double *errors, uint32_t count);
/* The gyro's reading this period into *value: 1, or 0 if a new block of errors is needed first. */
int lls_plant_gyro_reading(lls_plant *plant, double *value);

/* The servo's inputs of this period (encoder angles, switches, gyro); 0 if a gyro block is needed. */
int lls_plant_servo_input(lls_plant *plant, lls_servo_input *input);

/* The in-plane force (x, y) [N] side's pin took in the last physics step, world frame, MuJoCo's sign
 * (of the constraint on the foot); (0, 0) if it held none. Its magnitude is what the claws must hold. */
void lls_plant_pin_force(const lls_plant *plant, int32_t side, double force[2]);

/* Advance one control period (the latest setpoints, casters and push, then the substeps). */
void lls_plant_step(lls_plant *plant);

/* sizeof lls_plant_config (0), lls_plant (1), lls_stance_transition (2), lls_loop (3), for bindings. */
uint32_t lls_plant_abi_size(uint32_t which);

#ifdef __cplusplus
}
#endif
#endif
