/* bn_json_lines: see bn_json_lines.h.  Fixed code shipped with bnc, copied beside the
 * generated files of a driver. */
#include "bn_json_lines.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void bn_fail(const bn_reader *r, const char *what, const char *name)
{
    fflush(stdout);
    if (name) {
        fprintf(stderr, "%s:%ld: %s `%s`\n", r->name, r->line, what, name);
    } else {
        fprintf(stderr, "%s:%ld: %s\n", r->name, r->line, what);
    }
    exit(1);
}

static int bn_peek(bn_reader *r)
{
    if (r->peeked == -2) {
        r->peeked = getc(r->file);
    }
    return r->peeked;
}

static int bn_next(bn_reader *r)
{
    int c = bn_peek(r);
    r->peeked = -2;
    return c;
}

static void bn_skip_space(bn_reader *r)
{
    int c = bn_peek(r);
    while (c == ' ' || c == '\t' || c == '\r') {
        bn_next(r);
        c = bn_peek(r);
    }
}

static void bn_expect(bn_reader *r, int wanted, const char *message)
{
    bn_skip_space(r);
    if (bn_next(r) != wanted) {
        bn_fail(r, message, 0);
    }
}

static int bn_hex(int c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

/* A JSON string into `text` (NUL-terminated, truncated at BN_KEY_MAX - 1 bytes; a
 * truncated or non-ASCII key matches no name, which `*exact` reports). */
static void bn_string(bn_reader *r, char *text, int *exact)
{
    int length = 0, c;
    *exact = 1;
    bn_expect(r, '"', "malformed JSON: expected a string");
    for (;;) {
        c = bn_next(r);
        if (c == EOF || c == '\n') {
            bn_fail(r, "malformed JSON: unterminated string", 0);
        }
        if (c == '"') {
            break;
        }
        if (c == '\\') {
            c = bn_next(r);
            switch (c) {
            case '"': case '\\': case '/':
                break;
            case 'b': c = '\b'; break;
            case 'f': c = '\f'; break;
            case 'n': c = '\n'; break;
            case 'r': c = '\r'; break;
            case 't': c = '\t'; break;
            case 'u': {
                int i, code = 0;
                for (i = 0; i < 4; ++i) {
                    int digit = bn_hex(bn_next(r));
                    if (digit < 0) {
                        bn_fail(r, "malformed JSON: bad \\u escape", 0);
                    }
                    code = code * 16 + digit;
                }
                if (code == 0 || code >= 128) {
                    *exact = 0;
                    code = '?';
                }
                c = code;
                break;
            }
            default:
                bn_fail(r, "malformed JSON: bad escape", 0);
            }
        } else if (c < 32 || c >= 128) {
            if (c < 32) {
                bn_fail(r, "malformed JSON: control character in string", 0);
            }
            *exact = 0;
        }
        if (length < BN_KEY_MAX - 1) {
            text[length++] = (char)c;
        } else {
            *exact = 0;
        }
    }
    text[length] = '\0';
}

/* The kinds of JSON values an input can be. */
enum { BN_REAL, BN_INTEGER, BN_BOOL, BN_OTHER };

static int bn_word(bn_reader *r, const char *rest)
{
    while (*rest) {
        if (bn_next(r) != *rest) {
            return 0;
        }
        ++rest;
    }
    return 1;
}

/* Appends the run of decimal digits that follows to text[*length ...]; returns how many. */
static int bn_digits(bn_reader *r, char *text, int *length)
{
    int digits = 0, c = bn_peek(r);
    while (c >= '0' && c <= '9' && *length < BN_NUMBER_MAX - 1) {
        text[(*length)++] = (char)bn_next(r);
        c = bn_peek(r);
        ++digits;
    }
    return digits;
}

/* One scalar JSON value: a number (JSON grammar, plus Python's NaN / Infinity tokens),
 * true or false.  Returns its kind and stores its value. */
static int bn_scalar(bn_reader *r, double *value, const char **describe)
{
    char text[BN_NUMBER_MAX];
    int length = 0, c, integer = 1, digits = 0;
    bn_skip_space(r);
    c = bn_peek(r);
    if (c == 't' || c == 'f') {
        bn_next(r);
        if (!bn_word(r, c == 't' ? "rue" : "alse")) {
            bn_fail(r, "malformed JSON", 0);
        }
        *value = c == 't' ? 1.0 : 0.0;
        *describe = c == 't' ? "true" : "false";
        return BN_BOOL;
    }
    if (c == 'n') {
        bn_next(r);
        if (!bn_word(r, "ull")) {
            bn_fail(r, "malformed JSON", 0);
        }
        *describe = "null";
        return BN_OTHER;
    }
    if (c == 'N') {
        bn_next(r);
        if (!bn_word(r, "aN")) {
            bn_fail(r, "malformed JSON", 0);
        }
        *value = NAN;
        *describe = "NaN";
        return BN_REAL;
    }
    if (c == 'I' || c == '-') {
        if (c == '-') {
            text[length++] = (char)bn_next(r);
            c = bn_peek(r);
        }
        if (c == 'I') {
            bn_next(r);
            if (!bn_word(r, "nfinity")) {
                bn_fail(r, "malformed JSON", 0);
            }
            *value = length ? -HUGE_VAL : HUGE_VAL;
            *describe = "Infinity";
            return BN_REAL;
        }
    }
    if (c == '"' || c == '[' || c == '{') {
        *describe = c == '"' ? "a string" : (c == '[' ? "a list" : "an object");
        return BN_OTHER;
    }
    /* -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)? */
    c = bn_peek(r);
    if (c == '0') {
        text[length++] = (char)bn_next(r);
        digits = 1;
    } else {
        digits = bn_digits(r, text, &length);
    }
    if (!digits) {
        bn_fail(r, "malformed JSON: expected a value", 0);
    }
    c = bn_peek(r);
    if (c == '.') {
        integer = 0;
        text[length++] = (char)bn_next(r);
        digits = bn_digits(r, text, &length);
        c = bn_peek(r);
        if (!digits) {
            bn_fail(r, "malformed JSON: bad number", 0);
        }
    }
    if (c == 'e' || c == 'E') {
        integer = 0;
        text[length++] = (char)bn_next(r);
        c = bn_peek(r);
        if ((c == '+' || c == '-') && length < BN_NUMBER_MAX - 1) {
            text[length++] = (char)bn_next(r);
        }
        digits = bn_digits(r, text, &length);
        if (!digits) {
            bn_fail(r, "malformed JSON: bad number", 0);
        }
    }
    if (length >= BN_NUMBER_MAX - 1) {
        bn_fail(r, "number too long", 0);
    }
    text[length] = '\0';
    *value = strtod(text, 0);
    *describe = "a number";
    if (integer) {
        if (*value == 0.0) {
            *value = 0.0; /* Python's int -0 is 0 */
        }
        return BN_INTEGER;
    }
    return BN_REAL;
}

/* Reads the value of declared input `input` (`name` for messages). */
static void bn_input_value(bn_reader *r, const bn_record_schema *schema, void *inputs, int input,
                           const char *name)
{
    double value = 0.0;
    const char *describe = "";
    int kind, size = schema->input_sizes[input], is_bool = schema->input_is_bool[input];
    int element = 0;
    bn_skip_space(r);
    if (size == 0) {
        kind = bn_scalar(r, &value, &describe);
        if (is_bool ? kind != BN_BOOL : (kind != BN_REAL && kind != BN_INTEGER)) {
            bn_fail(r, is_bool ? "input must be true or false:" : "input must be a number:", name);
        }
        if (kind == BN_INTEGER && (value == HUGE_VAL || value == -HUGE_VAL)) {
            bn_fail(r, "input is too large for a real:", name);
        }
        schema->store(inputs, input, 0, value);
        return;
    }
    if (bn_peek(r) != '[') {
        bn_fail(r, is_bool ? "input needs a list of booleans:" : "input needs a list of numbers:", name);
    }
    bn_next(r);
    bn_skip_space(r);
    if (bn_peek(r) == ']') {
        bn_next(r);
    } else {
        for (;;) {
            kind = bn_scalar(r, &value, &describe);
            if (is_bool ? kind != BN_BOOL : (kind != BN_REAL && kind != BN_INTEGER)) {
                bn_fail(r, is_bool ? "element must be true or false in input" : "element must be a number in input",
                        name);
            }
            if (kind == BN_INTEGER && (value == HUGE_VAL || value == -HUGE_VAL)) {
                bn_fail(r, "element is too large for a real in input", name);
            }
            schema->store(inputs, input, element, value);
            ++element;
            bn_skip_space(r);
            if (bn_peek(r) == ',') {
                bn_next(r);
                continue;
            }
            bn_expect(r, ']', "malformed JSON: expected , or ]");
            break;
        }
    }
    if (element != size) {
        bn_fail(r, "wrong number of values for input", name);
    }
}

static const char *bn_input_name(const bn_record_schema *schema, int input)
{
    return schema->input_names[input];
}

static const char *bn_state_sensor_name(const bn_record_schema *schema, int sensor)
{
    return schema->sensor_is_state[sensor] ? schema->sensor_name(sensor) : 0;
}

/* The one of `n` names (`name_of`, 0 for one that cannot match) equal to `key`, searched
 * from the one after the last found (`*next`): hosts write the keys in declaration order,
 * so the first comparison usually matches; -1 for none. */
static int bn_find(const bn_record_schema *schema, int n, const char *(*name_of)(const bn_record_schema *, int),
                   int *next, const char *key)
{
    int i;
    for (i = 0; i < n; ++i) {
        int at = *next + i < n ? *next + i : *next + i - n;
        const char *name = name_of(schema, at);
        if (name && strcmp(key, name) == 0) {
            *next = at + 1;
            return at;
        }
    }
    return -1;
}

void bn_reader_open(bn_reader *r, FILE *file, const char *name)
{
    r->file = file;
    r->name = name;
    r->line = 0;
    r->peeked = -2;
    r->next_input = r->next_sensor = 0;
}

int bn_read_record(bn_reader *r, const bn_record_schema *schema, void *state, void *inputs)
{
    char key[BN_KEY_MAX];
    int i, c, exact;
    for (;;) {
        ++r->line;
        bn_skip_space(r);
        c = bn_peek(r);
        if (c == EOF) {
            return 0;
        }
        if (c != '\n') {
            break;
        }
        bn_next(r);
    }
    for (i = 0; i < schema->n_inputs; ++i) {
        schema->seen[i] = 0;
    }
    bn_expect(r, '{', "malformed JSON: expected an object");
    bn_skip_space(r);
    if (bn_peek(r) == '}') {
        bn_next(r);
    } else {
        for (;;) {
            int found;
            bn_string(r, key, &exact);
            bn_expect(r, ':', "malformed JSON: expected :");
            found = exact ? bn_find(schema, schema->n_inputs, bn_input_name, &r->next_input, key) : -1;
            if (found >= 0) {
                bn_input_value(r, schema, inputs, found, key);
                schema->seen[found] = 1;
            } else {
                int sensor = exact ? bn_find(schema, schema->n_sensors, bn_state_sensor_name, &r->next_sensor, key) : -1;
                if (sensor < 0) {
                    bn_fail(r, "unknown input", key);
                } else {
                    double value = 0.0;
                    const char *describe = "";
                    int kind = bn_scalar(r, &value, &describe);
                    if (kind == BN_BOOL || (kind == BN_INTEGER && value >= 0.0)) {
                        schema->set_count(state, sensor, value >= 2147483647.0 ? 2147483647 : (int)value);
                    } else {
                        bn_fail(r, "state proposition must be true, false or a count >= 0:", key);
                    }
                }
            }
            bn_skip_space(r);
            if (bn_peek(r) == ',') {
                bn_next(r);
                continue;
            }
            bn_expect(r, '}', "malformed JSON: expected , or }");
            break;
        }
    }
    bn_skip_space(r);
    c = bn_next(r);
    if (c != '\n' && c != EOF) {
        bn_fail(r, "malformed JSON: extra data after the object", 0);
    }
    if (c == EOF) {
        r->peeked = EOF;
    }
    for (i = 0; i < schema->n_inputs; ++i) {
        if (!schema->seen[i]) {
            bn_fail(r, "missing input", schema->input_names[i]);
        }
    }
    return 1;
}
