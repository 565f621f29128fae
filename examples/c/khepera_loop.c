/* A robot's main loop around the generated Khepera network.
 *
 * Firmware owns the network's state and calls khepera_init once, then, every control
 * period, reads the sensors into a khepera_inputs struct, lets the network choose a
 * behavior and applies the outputs to the motors and the charger.  With the program's
 * `plan` block the generated code also has the behavior search tree (khepera_plan); this
 * loop then asks it for the next behavior through a forward model of the robot, the
 * planner's two hooks `predict` and `observe`.
 *
 *     bnc compile examples/khepera.bn -o build
 *     cc -std=c99 -Wall -Wextra -Werror -pedantic -O2 -Ibuild examples/c/khepera_loop.c \
 *        build/khepera.c -lm -o khepera_loop && ./khepera_loop
 *
 * The "robot" here is a stand-in for the firmware's drivers: a disc on an empty
 * 1000 x 1000 mm floor with the lamp at (875, 875), the Khepera world's light model and
 * battery bookkeeping (spec/khepera.md), no obstacles.  Replace robot_read and
 * robot_apply by the real drivers; everything else stays.
 */
#include "khepera.h"

#include <math.h>
#include <stdio.h>

#define PERIODS 1500            /* control periods to run */
#define LAMP_X 875.0
#define LAMP_Y 875.0

typedef struct {
    double x, y, heading;       /* mm, mm, rad */
    double battery;             /* 0 .. 1000 */
} robot;

/* Where each of the 8 sensors faces, degrees from straight ahead (left positive). */
static const double facing[8] = {90.0, 45.0, 0.0, 0.0, -45.0, -90.0, 180.0, 180.0};

/* The sensor drivers: IR proximity (nothing within reach on the empty floor), ambient
 * light (500 dark, lower is brighter), the battery level, the distance to the lamp. */
static void robot_read(const robot *r, khepera_inputs *in)
{
    int i;
    double dx = LAMP_X - r->x, dy = LAMP_Y - r->y, d = sqrt(dx * dx + dy * dy);
    for (i = 0; i < 8; ++i) {
        double a = r->heading + facing[i] * 3.14159265358979 / 180.0;
        double cosine = d > 0.0 ? (cos(a) * dx + sin(a) * dy) / d : 1.0;
        in->ir[i] = 0.0;
        in->light[i] = 500.0 - 450.0 * (15.0 / (15.0 + d)) * (1.0 + cosine) * 0.5;
    }
    in->battery = r->battery;
    in->light_dist = d;
    in->in_area = r->x >= 750.0 && r->y >= 750.0;
}

/* The motor and charger drivers: wheel speeds -10 .. 10 (10 is 5 mm a period), the
 * battery drained by effort and filled while charging in the area. */
static void robot_apply(robot *r, const khepera_outputs *out)
{
    double left = out->left, right = out->right;
    left = left > 10.0 ? 10.0 : left < -10.0 ? -10.0 : left;
    right = right > 10.0 ? 10.0 : right < -10.0 ? -10.0 : right;
    if (r->battery <= 0.0) {
        left = right = 0.0;
    }
    r->heading += 0.5 * (right - left) / 53.0;
    r->x += 0.25 * (left + right) * cos(r->heading);
    r->y += 0.25 * (left + right) * sin(r->heading);
    r->x = r->x < 27.5 ? 27.5 : r->x > 972.5 ? 972.5 : r->x;
    r->y = r->y < 27.5 ? 27.5 : r->y > 972.5 ? 972.5 : r->y;
    r->battery -= 0.005 + 0.03 * (fabs(left) + fabs(right)) / 20.0;
    if (out->charge && r->x >= 750.0 && r->y >= 750.0) {
        r->battery += 2.0;
    }
    r->battery = r->battery < 0.0 ? 0.0 : r->battery > 1000.0 ? 1000.0 : r->battery;
}

#ifdef KHEPERA_PLAN_DEPTH
/* The planner's forward model: one predicted robot per depth of the tree (slot 0 is the
 * real one).  predict runs `behavior` for one period from slot `from` into slot `to`;
 * observe reads a slot's sensors.  A behavior's outputs depend on what it reads, so
 * predict reads the slot it starts from and asks the network for those outputs. */
typedef struct {
    robot slot[KHEPERA_PLAN_DEPTH + 1];
    const khepera_state *network;
} forward_model;

static void model_predict(void *context, int from, int to, int behavior)
{
    forward_model *m = context;
    khepera_inputs in;
    khepera_outputs out;
    robot_read(&m->slot[from], &in);
    khepera_outputs_of(m->network, &in, behavior, &out);
    m->slot[to] = m->slot[from];
    robot_apply(&m->slot[to], &out);
}

static void model_observe(void *context, int slot, khepera_inputs *inputs, int *counts)
{
    forward_model *m = context;
    (void)counts;               /* this network has no state propositions */
    robot_read(&m->slot[slot], inputs);
}
#endif

int main(void)
{
    static khepera_state network;       /* static: no heap, and not on a small stack */
    static khepera_inputs in;
    static khepera_outputs out;
    robot bot = {150.0, 150.0, 0.0, 420.0};
    long chosen[KHEPERA_N_BEHAVIORS] = {0};
    int period, behavior, first_recharge = -1;
#ifdef KHEPERA_PLAN_DEPTH
    static khepera_planner planner;
    static forward_model model;
    khepera_world_model hooks;
    hooks.context = &model;
    hooks.predicts_inputs = 1;          /* leaves ranked by the program's `score` */
    hooks.predict = model_predict;
    hooks.observe = model_observe;
#endif

    khepera_init(&network);
    for (period = 0; period < PERIODS; ++period) {
        robot_read(&bot, &in);
#ifdef KHEPERA_PLAN_DEPTH
        /* Plan from the committed state, before this tick spreads, then spread and
         * commit the plan's first behavior (the network's own winner when there is no
         * plan or that behavior is not executable now). */
        model.slot[0] = bot;
        model.network = &network;
        {
            int winner, planned = -1;
            if (khepera_plan(&planner, &network, &in, &hooks) > 0) {
                planned = khepera_plan_step(&planner, 0);
            }
            winner = khepera_spread(&network, &in);
            behavior = planned >= 0 && khepera_executable(&network, planned) ? planned : winner;
            khepera_commit(&network, behavior);     /* exactly one commit per spread */
            khepera_outputs_of(&network, &in, behavior, &out);
        }
#else
        behavior = khepera_step(&network, &in, &out);       /* one tick: choose and run */
#endif
        robot_apply(&bot, &out);
        if (behavior >= 0) {
            chosen[behavior] += 1;
        }
        if (behavior == KHEPERA_B_RECHARGE_BATTERY && first_recharge < 0) {
            first_recharge = period;
        }
    }
    printf("%d periods, first recharge in period %d, battery %.1f at (%.0f, %.0f)\n", PERIODS,
           first_recharge, bot.battery, bot.x, bot.y);
    for (behavior = 0; behavior < KHEPERA_N_BEHAVIORS; ++behavior) {
        printf("  %-18s %5ld periods\n", khepera_behavior_name(behavior), chosen[behavior]);
    }
    return first_recharge >= 0 ? 0 : 1;
}
