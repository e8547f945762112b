// jFuzzyLogic evaluating one FCL file (tools/jfuzzylogic_corpus.py builds jFuzzyLogic from its sources and runs
// this): java Eval FILE IN1,IN2,.. OUT1,OUT2,.. reads one line of input values per point from stdin, in the
// order of the input names, and prints the outputs' values per line, in the order of the output names.
import java.io.BufferedReader;
import java.io.InputStreamReader;

import net.sourceforge.jFuzzyLogic.FIS;
import net.sourceforge.jFuzzyLogic.FunctionBlock;

public class Eval {
    public static void main(String[] args) throws Exception {
        FIS fis = FIS.load(args[0], false);
        if (fis == null) throw new RuntimeException("jFuzzyLogic could not read " + args[0]);
        FunctionBlock fb = fis.getFunctionBlock(null);
        String[] ins = args[1].split(","), outs = args[2].split(",");
        BufferedReader in = new BufferedReader(new InputStreamReader(System.in));
        StringBuilder out = new StringBuilder();
        for (String line; (line = in.readLine()) != null;) {
            if (line.trim().isEmpty()) continue;
            String[] x = line.trim().split("\\s+");
            for (int i = 0; i < ins.length; i++) fb.setVariable(ins[i], Double.parseDouble(x[i]));
            fb.evaluate();
            for (int o = 0; o < outs.length; o++)
                out.append(o > 0 ? " " : "").append(Double.toString(fb.getVariable(outs[o]).getValue()));
            out.append("\n");
        }
        System.out.print(out);
    }
}
