#!/usr/bin/env python3
"""Total eigenvalue sensitivities of the hanging carrier at its static equilibrium
(tests/fixtures/operating_point/hanging_carrier.sdm), independently of symdyn: SymPy's
Lagrangian (M, K = dG/dq, C), q* re-solved by mpmath at 30 digits for p ± h
(h = 1e-8 p), the eigenvalues of A = [0 I; -M^-1 K  -M^-1 C] by mpmath, central
differences. tests/numerics/sensitivities.rs holds the digits it prints.

    python3 tools/sensitivity_references.py
"""
import sympy as sp, mpmath
mpmath.mp.dps=30
x,th,xd,thd=sp.symbols('x th xd thd')
mc,mp,L,k1,k3,c,kt,th0,ct,g=sp.symbols('mc mp L k1 k3 c kt th0 ct g')
T=sp.Rational(1,2)*mc*xd**2+sp.Rational(1,2)*mp*((L*sp.cos(th)*thd)**2+(xd-L*sp.sin(th)*thd)**2)
V=-mc*g*x-mp*g*(x+L*sp.cos(th))+sp.Rational(1,2)*k1*x**2+sp.Rational(1,4)*k3*x**4+sp.Rational(1,2)*kt*(th-th0)**2
q=[x,th];qd=[xd,thd]
M=sp.Matrix(2,2,lambda i,j: sp.diff(T,qd[i],qd[j]))
G=sp.Matrix([sp.diff(V,v) for v in q])
K=G.jacobian(q)
C=sp.diag(c,ct)
vals=dict(mc=2,mp=0.5,L=0.3,k1=400,k3=2e5,c=2,kt=1.5,th0=0.6,ct=0.05,g=9.81)
def lam(over):
    v=dict(vals); v.update(over)
    sub={sp.Symbol(k):mpmath.mpf(val) for k,val in v.items()}
    Gs=G.subs(sub); Ks=K.subs(sub)
    f=sp.lambdify(q,list(Gs),'mpmath'); J=sp.lambdify(q,Ks.tolist(),'mpmath')
    s=mpmath.findroot(lambda a,b:f(a,b),[0,0],J=lambda a,b:J(a,b))
    at={x:s[0],th:s[1]}
    Mn=mpmath.matrix(M.subs(sub).subs(at).evalf(30).tolist()); Kn=mpmath.matrix(Ks.subs(at).evalf(30).tolist()); Cn=mpmath.matrix(C.subs(sub).evalf(30).tolist())
    Mi=Mn**-1
    A=mpmath.zeros(4,4)
    for i in range(2):
        A[i,i+2]=1
        for j in range(2):
            A[i+2,j]=-(Mi*Kn)[i,j]; A[i+2,j+2]=-(Mi*Cn)[i,j]
    E,_=mpmath.eig(A)
    return sorted([e for e in E if mpmath.im(e)>0], key=lambda e: mpmath.im(e))
for p in ['g','th0','k1']:
    h=mpmath.mpf('1e-8')*vals[p]
    a=lam({p:vals[p]+h}); b=lam({p:vals[p]-h})
    print(p, [mpmath.nstr((u-w)/(2*h),8) for u,w in zip(a,b)])
print(lam({}))
