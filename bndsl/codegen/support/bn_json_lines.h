/* bn_json_lines: a reader for the input records of a bnc step driver, one flat JSON object
 * per line (input name -> number, bool or list of them; a state proposition's name -> true,
 * false or a count).  Fixed code shipped with bnc and copied beside the generated files:
 * the driver describes its network's inputs and propositions in a `bn_record_schema` and
 * receives the values through its callbacks, so nothing here depends on a network.
 * C99, no heap; every error names the line and the input and exits with status 1. */
#ifndef BN_JSON_LINES_H
#define BN_JSON_LINES_H

#include <stdio.h>

#define BN_KEY_MAX 256
#define BN_NUMBER_MAX 512

typedef struct {
    FILE *file;
    const char *name;   /* for messages: the file name or <stdin> */
    long line;
    int peeked;         /* the next character, -2 when none was read ahead */
    int next_input;     /* where the search for the next key's input starts */
    int next_sensor;    /* likewise for a state proposition */
} bn_reader;

/* What a driver's records may hold, and where their values go. */
typedef struct {
    int n_inputs;
    const char *const *input_names;
    const int *input_sizes;          /* array length, 0 for a scalar */
    const int *input_is_bool;
    int n_sensors;
    const int *sensor_is_state;      /* which sensors a key may set the count of */
    const char *(*sensor_name)(int sensor);
    unsigned char *seen;             /* scratch: one flag per input, n_inputs of them */
    void (*store)(void *inputs, int input, int element, double value);
    void (*set_count)(void *state, int sensor, int count);
} bn_record_schema;

void bn_reader_open(bn_reader *r, FILE *file, const char *name);

/* Reads one line's object: its inputs through `store`, its counts through `set_count`.
 * Returns 0 at the end of the input, 1 after a record; every input must be present. */
int bn_read_record(bn_reader *r, const bn_record_schema *schema, void *state, void *inputs);

#endif
