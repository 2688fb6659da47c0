import statistics as st, sys
from pathlib import Path
b=[l.split() for l in open(Path(__file__).parent / 'results/it_base.txt')]
n=[l.split() for l in open(sys.argv[1])]
for scn in ['linear_pour','tree_mug','divergent_tree','milk_mug']:
    rb=[x for x in b if x[0]==scn]; rn=[x for x in n if x[0]==scn]
    its=[int(x[2]) for x in rn]
    d=[(float(y[3])-float(x[3]))/float(x[3])*100 for x,y in zip(rb,rn)]
    print('%-15s it %5.1f -> %5.1f  max %3d  c2 %.4f -> %.4f  per-sample dc2%% min %.2f max %.2f  %s'%(scn, st.median(int(x[2]) for x in rb), st.median(its), max(its), st.mean(float(x[3]) for x in rb), st.mean(float(x[3]) for x in rn), min(d), max(d), set(x[4] for x in rn)))
