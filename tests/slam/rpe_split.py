#!/usr/bin/python3
"""RPE (docs/metrics.md: translation of the relative pose over 10 s) split by whether both ends of the interval
lie in the same submap ("in") or in different ones ("across"), for est/slam.tum and est/dr.tum against
truth/trajectory.tum (nearest truth sample at or after each ping time; submaps of est/submaps.csv by ping index).
usage: tests/slam/rpe_split.py RUN_DIR [RUN_DIR...]   (docs/slam.md "The issue's goals: the measured gap")"""
import sys, csv, numpy as np
def tum(p):
    a=np.loadtxt(p, comments='#'); return a
def R(q):
    x,y,z,w=q
    return np.array([[1-2*(y*y+z*z),2*(x*y-z*w),2*(x*z+y*w)],[2*(x*y+z*w),1-2*(x*x+z*z),2*(y*z-x*w)],[2*(x*z-y*w),2*(y*z+x*w),1-2*(x*x+y*y)]])
for run in sys.argv[1:]:
    T=tum(run+'/truth/trajectory.tum'); S=tum(run+'/est/slam.tum'); D=tum(run+'/est/dr.tum')
    sub=list(csv.DictReader(open(run+'/est/submaps.csv')))
    owner=np.full(len(S),-1)
    for k,r in enumerate(sub): owner[int(r['first_ping']):int(r['last_ping'])+1]=k
    ti=np.searchsorted(T[:,0],S[:,0]); ti=np.clip(ti,0,len(T)-1)
    def rel(A,i,j,isT=False):
        Ri=R(A[i,4:8]); return Ri.T@(A[j,1:4]-A[i,1:4]), Ri.T@R(A[j,4:8])
    res={'in':{'slam':[],'dr':[]},'across':{'slam':[],'dr':[]}}
    jidx=np.searchsorted(S[:,0],S[:,0]+10.0)
    for i in range(len(S)):
        j=jidx[i]
        if j>=len(S) or abs(S[j,0]-S[i,0]-10)>0.5: continue
        tT,RT=rel(T,ti[i],ti[j])
        key='in' if owner[i]==owner[j] and owner[i]>=0 else 'across'
        for name,A in (('slam',S),('dr',D)):
            tE,RE=rel(A,i,j)
            res[key][name].append(np.linalg.norm(RT.T@(tE-tT)))
    out=[]
    for key in ('in','across'):
        s=np.sqrt(np.mean(np.square(res[key]['slam']))); d=np.sqrt(np.mean(np.square(res[key]['dr'])))
        out.append('%s n=%d slam %.4f dr %.4f ratio %.2f'%(key,len(res[key]['slam']),s,d,s/d))
    print(run.split('/')[-1],' | '.join(out))
