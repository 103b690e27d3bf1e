# Fig. 2a: friction mu(I) per C, law mu_d(I) g(I,C,K)
# re-render: cd figures && gnuplot fig2a.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig2a.png'
set title "Fig. 2a:\nfriction mu(I) per C, law mu_d(I) g(I,C,K) (K = 0.001)" noenhanced
set xlabel 'I' noenhanced
set ylabel 'mu' noenhanced
set logscale x
set key outside right noenhanced
set grid
set datafile commentschars '#'
K = 0.001
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
mu0 = 0.263903
mu2 = 0.866541
I0 = 0.40172
b = 0.533372
I1 = 0.0552073
model(x, c, i) = (mu0 + (mu2 - mu0)/(1 + I0/x)) * (1 + b*(c*sqrt(K)/x)/(1 + I1/x))
plot 'fig2a.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     model(x, 0, 0) with lines lc 1 notitle, \
     'fig2a.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     model(x, 0.5, 0) with lines lc 2 notitle, \
     'fig2a.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     model(x, 1, 0) with lines lc 3 notitle, \
     'fig2a.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     model(x, 2, 0) with lines lc 4 notitle, \
     'fig2a.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     model(x, 5, 0) with lines lc 5 notitle, \
     'fig2a.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10', \
     model(x, 10, 0) with lines lc 6 notitle
