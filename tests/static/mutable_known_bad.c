/* Known bad for the "no mutable globals" check of tests/run_all.sh: a global and a
 * function-local static, both writable state. The check must name both. */
int known_bad_counter;

int known_bad_bump(void)
{
    static int hidden = 3;
    return ++known_bad_counter + hidden++;
}
