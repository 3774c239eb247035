
import org.orekit.models.earth.atmosphere.NRLMSISE00InputParameters;
import org.orekit.time.AbsoluteDate;
public class ConstantMsisInputs implements NRLMSISE00InputParameters {
    private static final long serialVersionUID = 1L;
    private final double f107, f107a; private final double[] ap;
    public ConstantMsisInputs(double f107, double f107a, double ap) {
        this.f107 = f107; this.f107a = f107a;
        this.ap = new double[] {ap, ap, ap, ap, ap, ap, ap};
    }
    public AbsoluteDate getMinDate() { return AbsoluteDate.PAST_INFINITY; }
    public AbsoluteDate getMaxDate() { return AbsoluteDate.FUTURE_INFINITY; }
    public double getDailyFlux(AbsoluteDate d) { return f107; }
    public double getAverageFlux(AbsoluteDate d) { return f107a; }
    public double[] getAp(AbsoluteDate d) { return ap; }
}
