/* Known-bad input of the MISRA step of make test: cppcheck's MISRA C:2012 addon must report
 * the goto below (rule 15.1, not among the project's deviations). If it does not, cppcheck
 * or its addon is missing or not working, and the step's silence over firmware/ would mean
 * nothing. Never compiled into anything. */
int misra_known_bad(int n)
{
    int v = n;
    if (v > 0) {
        goto out;
    }
    v = -v;
out:
    return v;
}
