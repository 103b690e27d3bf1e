# Fig. 2c: friction enhancement g = mu/mu_d(I) against sqrt(K) at fixed I and C, law g
# re-render: cd figures && gnuplot fig2c.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig2c.png'
set title "Fig. 2c:\nfriction enhancement g = mu/mu_d(I) against sqrt(K) at fixed I and C, law g" noenhanced
set xlabel 'sqrt(K)' noenhanced
set ylabel 'g = mu / mu_d(I)' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
K = 0.001
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
b = 0.533372
I1 = 0.0552073
model(x, c, i) = 1 + b*(c*x/i)/(1 + I1/i)
plot 'fig2c.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 2, I = 0.052', \
     model(x, 2, 0.052) with lines lc 1 notitle, \
     'fig2c.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 2, I = 0.17', \
     model(x, 2, 0.17) with lines lc 2 notitle, \
     'fig2c.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 10, I = 0.052', \
     model(x, 10, 0.052) with lines lc 3 notitle, \
     'fig2c.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 10, I = 0.17', \
     model(x, 10, 0.17) with lines lc 4 notitle
