%% Константы блока (Block constants)
g=9.81518; % Ускорение свободного падения (Free-fall acceleration)
d2r=1/3600*pi/180; % Переход от угл.сек к радианам (Conversion from arcseconds to radians)
dt=0.06; % Цикл решения навигационной задачи (T0) (Cycle of the navigation-problem solution (T0))
Tkor=295.5; % Момент ввода поправки в параметры движения (Instant at which the correction is introduced into the motion parameters)
PrKOR=0; % Признак ввода поправки (Flag: correction introduced)
PrF=0;
%% Задание массива погрешностей (Specification of the error array)
% % Случайные значения нормального распределения с "0-м" матожиданием и (Random values of a normal distribution with "0" mean and)
% заданной сигмой(СКО) (a given sigma (RMS))
% dABG=[normrnd(0,10/3); normrnd(0,10/3); normrnd(0,102/3)].*d2r; % 3СКО альфа=10угл.сек, бета=10угл.сек, гамма=1,7 угл.мин (3 sigma: alpha = 10 arcsec, beta = 10 arcsec, gamma = 1.7 arcmin)
% dD=[normrnd(0,10/3); normrnd(0,10/3); normrnd(0,10/3)].*d2r; % 3СКО дельта1=10угл.сек, дельта2=10угл.сек, дельта3=10угл.сек (3 sigma: delta1 = 10 arcsec, delta2 = 10 arcsec, delta3 = 10 arcsec)
% dro=[normrnd(0,3e-5/3); normrnd(0,3e-5/3); normrnd(0,3e-5/3)]; % 3СКО 0,003% (3 sigma 0.003%)
% dtau=[normrnd(0,3e-5/3); normrnd(0,3e-5/3); normrnd(0,3e-5/3)]; % 3СКО 0,003% от gt (3 sigma 0.003% of gt)
% dOMeps=[normrnd(0,0.03/3); normrnd(0,0.03/3); normrnd(0,0.03/3)].*d2r/g; % 3СКО 0.03 угл.сек/с на g (3 sigma 0.03 arcsec/s per g)
% dOMtau=[normrnd(0,0.055/3); normrnd(0,0.055/3); normrnd(0,0.055/3)].*d2r; % 3СКО 0.055 угл.сек/с (3 sigma 0.055 arcsec/s)
% dOMro=[normrnd(0,0.05/3); normrnd(0,0.05/3); normrnd(0,0.05/3)].*d2r/g; % 3СКО 0.05 угл.сек/с на g (3 sigma 0.05 arcsec/s per g)
% dOMnu=[normrnd(0,0.03/3); normrnd(0,0.03/3); normrnd(0,0.03/3)].*d2r/g^2; % 3СКО 0.03 угл.сек/с на g^2 (3 sigma 0.03 arcsec/s per g^2)
% dOMh=[normrnd(0,0.05/3); normrnd(0,0.05/3); normrnd(0,0.05/3)].*d2r/g; % 3СКО 0.05 угл.сек/с на g (3 sigma 0.05 arcsec/s per g)
% dV0=[normrnd(0,0.02/3),normrnd(0,0.02/3),normrnd(0,0.02/3)]; % 3СКО 0,02 м/с (3 sigma 0.02 m/s)
% Предельные 3сигма (3СКО) (Limiting 3-sigma values (3 RMS))
% dABG=[10; 10; 102].*d2r; % 3СКО альфа=10угл.сек, бета=10угл.сек, гамма=1,7 угл.мин (3 sigma: alpha = 10 arcsec, beta = 10 arcsec, gamma = 1.7 arcmin)
% dD=[10; 10; 10].*d2r; % 3СКО дельта1=10угл.сек, дельта2=10угл.сек, дельта3=10угл.сек (3 sigma: delta1 = 10 arcsec, delta2 = 10 arcsec, delta3 = 10 arcsec)
% dro=[3e-5; 3e-5; 3e-5]; % 3СКО 0,003% (3 sigma 0.003%)
% dtau=[3e-5; 3e-5; 3e-5]; % 3СКО 0,003% от gt (3 sigma 0.003% of gt)
% dOMeps=[0.03; 0.03; 0.03].*d2r/g; % 3СКО 0.03 угл.сек/с на g (3 sigma 0.03 arcsec/s per g)
% dOMtau=[0.055; 0.055; 0.055].*d2r; % 3СКО 0.055 угл.сек/с (3 sigma 0.055 arcsec/s)
% dOMro=[0.05; 0.05; 0.05].*d2r/g; % 3СКО 0.05 угл.сек/с на g (3 sigma 0.05 arcsec/s per g)
% dOMnu=[0.03; 0.03; 0.03].*d2r/g^2; % 3СКО 0.03 угл.сек/с на g^2 (3 sigma 0.03 arcsec/s per g^2)
% dOMh=[0.05; 0.05; 0.05].*d2r/g; % ЗСКО 0.05  угл.сек/с на г (3 sigma 0.05 arcsec/s per g)
% dV0=[0.02,0.02,0.02]; % ЗСКО 0,02 м/с (3 sigma 0.02 m/s)
% Xzad=[dABG; dD; dOMeps; dOMh; dOMnu; dOMro; dOMtau; dro; dtau; dV0'];

dABG=[10; 10; 102].*d2r; % ЗСКО альфа=10угл.сек, бета=10угл.сек, гамма=1,7 угл.мин (3 sigma: alpha = 10 arcsec, beta = 10 arcsec, gamma = 1.7 arcmin)
dD=[10; 10; 10].*d2r; % ЗСКО дельта1=10угл.сек, дельта2=10угл.сек, дельта3=10угл.сек (3 sigma: delta1 = 10 arcsec, delta2 = 10 arcsec, delta3 = 10 arcsec)
dro=[3e-5; 3e-5; 3e-5]; % ЗСКО 0,003% (3 sigma 0.003%)
dtau=[3e-5; 3e-5; 3e-5]; % ЗСКО 0,003% от gt (3 sigma 0.003% of gt)
dOMeps=[0.03; 0.03; 0.03].*d2r/g; % ЗСКО 0.03 угл.сек/с на г (3 sigma 0.03 arcsec/s per g)
dOMtau=[0.055; 0.055; 0.055].*d2r; % ЗСКО 0.055 угл.сек/с (3 sigma 0.055 arcsec/s)
dOMro=[0.05; 0.05; 0.05].*d2r/g; % ЗСКО 0.05  угл.сек/с на г (3 sigma 0.05 arcsec/s per g)
dOMnu=[0.03; 0.03; 0.03].*d2r/g^2; % ЗСКО 0.03  угл.сек/с на г2 (3 sigma 0.03 arcsec/s per g^2)
dOMh=[0.05; 0.05; 0.05].*d2r/g; % ЗСКО 0.05  угл.сек/с на г (3 sigma 0.05 arcsec/s per g)
dV0=[0.02,0.02,0.02]; % ЗСКО 0,02 м/с (3 sigma 0.02 m/s)
Xzad=[dABG; dD; dOMeps; dOMh; dOMnu; dOMro; dOMtau; dro; dtau; dV0'];
% ЗСКО для нормализации функций влияния из-за действия каждой единичной погрешности (3 sigma values for normalizing the influence functions due to the action of each unit error)
% Состав вектора погрешностей относительно единичной погрешности (нормирующие коэффициенты) (Composition of the error vector relative to the unit error (normalizing coefficients))
% DP_3S=[dABG dD dOMeps dOMh dOMnu dOMro dOMtau dro dtau dV0]
DP_3S=[10, 10, 102, 10, 10, 10,...
        0.03, 0.03, 0.03, 0.05, 0.05, 0.05,...
        0.03, 0.03, 0.03, 0.05, 0.05, 0.05, 0.055, 0.055, 0.055,...
        0.003, 0.003, 0.003, 0.000304, 0.000304, 0.000304, 0.02, 0.02, 0.02];
% Преобразование размерностей (Conversion of units)
p2br=[d2r; d2r; d2r; d2r; d2r; d2r; d2r/g; d2r/g; d2r/g;...
       d2r/g; d2r/g; d2r/g; d2r/g^2; d2r/g^2; d2r/g^2; ...
       d2r/g; d2r/g; d2r/g; d2r; d2r; d2r; 0.01; 0.01; 0.01;...
       0.01*g; 0.01*g; 0.01*g; 1; 1; 1];

%DP_9S2=diag(DP_3S.^2);
% Проверочный массив (задаются необходимые проверочные погрешности) (Check array (the required check errors are specified))
DP_3S_zad=[10, 10, 102, 10, 10, 10,...
           0.03, 0.03, 0.03, 0.05, 0.05, 0.05,...
           0.03, 0.03, 0.03, 0.05, 0.05, 0.05, 0.055, 0.055, 0.055,...
           0.003, 0.003, 0.003, 0.000306, 0.000306, 0.000306, 0.02, 0.02, 0.02];

% DP_3S_zad=[10, 10, 102, 10, 10, 10,...
%           0.03, 0.03, 0.03, 0.05, 0.05, 0.05,...
%           0.03, 0.03, 0.03, 0.05, 0.05, 0.05, 0.055, 0.055, 0.055,...
%           0.003, 0.003, 0.003, 0.000306, 0.000306, 0.000306, 0.02, 0.02, 0.02];
%% НУ решения НЗ (Initial conditions of the navigation-problem solution)
Om_z=7.292115e-05;
az=6378136;
alpha=1/298.257839303;
e2=2*alpha-alpha^2;
% Вход блока (Block input)
phi=Tst(1); % attitude
Pb=Tst(3); % azimuth
H0=Tst(4);
% Определение НУ (Determination of the initial conditions)
Cij=[-sin(phi)*cos(Pb) cos(phi)*cos(Pb) -sin(Pb);...
      cos(phi)          sin(phi)          0;...
      sin(phi)*sin(Pb) -cos(phi)*sin(Pb) -cos(Pb)];
C2=Cij(:,2);
C3=Cij(:,3);
Sm=az/sqrt(1-e2*Cij(2,2)^2);
Nm=Sm+H0;
xi0m=Nm*Cij(2,1);
eta0m=(Nm-Sm*e2)*Cij(2,2);
dzeta0m=0;

Rp(1,:)=(Cij*[xi0m;eta0m;dzeta0m])';
Vp(1,:)=-C3'.*(Om_z*xi0m)+dV0;
gp(1,:)=grav311(Rp(1,:), C2);

clear Cij C3 Sm xi0m phi H0 Nm eta0m dzeta0m Om_z az alpha e2
%% Нормирование функций влияния на 3 СКО (с единичной погрешности) (Normalization of the influence functions to 3 sigma (from a unit error))
for m=1:max(size(dR_X))
    dRX_Th_3S(m,:)=dR_X(m,2:end).*DP_3S;
    dRY_Th_3S(m,:)=dR_Y(m,2:end).*DP_3S;
    dRZ_Th_3S(m,:)=dR_Z(m,2:end).*DP_3S;
    dVX_Th_3S(m,:)=dV_X(m,2:end).*DP_3S;
    dVY_Th_3S(m,:)=dV_Y(m,2:end).*DP_3S;
    dVZ_Th_3S(m,:)=dV_Z(m,2:end).*DP_3S;
    % Вектор реализации по функциям влияния (нужен для проверки правильности матмодели) (Realization vector from the influence functions (needed to check the correctness of the mathematical model))
    dVX_3S(m,:)= [dV_X(m,1), dV_X(m,2:end)*DP_3S_zad'];
    dVY_3S(m,:)= [dV_Y(m,1), dV_Y(m,2:end)*DP_3S_zad'];
    dVZ_3S(m,:)= [dV_Z(m,1), dV_Z(m,2:end)*DP_3S_zad'];

    dRX_3S(m,:)= [dR_X(m,1), dR_X(m,2:end)*DP_3S_zad'];
    dRY_3S(m,:)= [dR_Y(m,1), dR_Y(m,2:end)*DP_3S_zad'];
    dRZ_3S(m,:)= [dR_Z(m,1), dR_Z(m,2:end)*DP_3S_zad'];
end
% НУ фильтра (Filter initial conditions)
N=1; % Момент начала фильтрации (Filtering start instant)
% h=613; % Количество шагов фильтрации (Number of filtering steps)
s_fv=size(dVZ_Th_3S,2); % Размер вектора ошибок (Size of the error vector)
H(:,:,1)=[dRX_Th_3S(N,:);dRY_Th_3S(N,:);dRZ_Th_3S(N,:);dVX_Th_3S(N,:);dVY_Th_3S(N,:);dVZ_Th_3S(N,:)];
X_oc(:,1)=zeros(s_fv,1);
Xp=zeros(s_fv,1);
P(:,:,1)=eye(s_fv);
RP=eye(6).*10^(-4);
j=2;
%% Формирование кажущейся скорости с добавлением ИО и решение НЗ (Forming the apparent velocity with IE added, and solving the navigation problem)
Wp(1,:)=[0,0,0,0]; % НУ (Initial conditions)
dDWp_(1,:)=dDW(1,2:4).*(1+dro')+dtau';
om_x(1)=dOMro(1)*dDWp_(1,1)*dt+dOMeps(1)*dDWp_(1,3)*dt+dOMh(1)*dDWp_(1,2)*dt+dOMnu(1)*dDWp_(1,1)*dDWp_(1,2)*dt+dOMtau(1)*dt; % *dt %*dDW(1,1)
om_y(1)=dOMro(2)*dDWp_(1,2)*dt+dOMeps(2)*dDWp_(1,3)*dt+dOMh(2)*dDWp_(1,1)*dt+dOMnu(2)*dDWp_(1,1)*dDWp_(1,2)*dt+dOMtau(2)*dt;
om_z(1)=dOMro(3)*dDWp_(1,3)*dt+dOMeps(3)*dDWp_(1,1)*dt+dOMh(3)*dDWp_(1,2)*dt+dOMnu(3)*dDWp_(1,2)*dDWp_(1,3)*dt+dOMtau(3)*dt;

Al_tn=[1, -om_z(1), om_y(1);...
        om_z(1), 1, -om_x(1);...
        -om_y(1), om_x(1), 1];

Del=[1 0 dD(1);
      dD(2) 1 dD(3);
      0 0 1];

Al0=[1, -dABG(1), dABG(3);...
      dABG(1), 1, -dABG(2);...
      -dABG(3), dABG(2), 1];

Al_t(:, :, 1)=Al0*Al_tn;

dDWp(1, :)=Al_t(:, :, 1)*Del*dDWp_(1, :)' ;

for k=1:16:(max(size(dDW))-16)

    for n=(k+1):(k+16)
        dDWp_(n, :)=dDW(n, 2:4) .* (1+drow)+dtau';

om_x(n)=dOMro(1)*dDWp_(n,1)*dt+dOMeps(1)*dDWp_(n,3)*dt+dOMh(1)*dDWp_(n,2)*dt+dOMnu(1)*dDWp_(n,1)*dDWp_(n,2)*dt+dOMtau(1)*dt;

om_y(n)=dOMro(2)*dDWp_(n,2)*dt+dOMeps(2)*dDWp_(n,3)*dt+dOMh(2)*dDWp_(n,1)*dt+dOMnu(2)*dDWp_(n,1)*dDWp_(n,2)*dt+dOMtau(2)*dt;

om_z(n)=dOMro(3)*dDWp_(n,3)*dt+dOMeps(3)*dDWp_(n,1)*dt+dOMh(3)*dDWp_(n,2)*dt+dOMnu(3)*dDWp_(n,2)*dDWp_(n,3)*dt+dOMtau(3)*dt;

        Al_tn(:, :, n)=[1, -om_z(n), om_y(n);...
                        om_z(n), 1, -om_x(n);...
                        -om_y(n), om_x(n), 1];

        Al_t(:, :, n)=Al_t(:, :, n-1)*Al_tn(:, :, n);

        dDWp(n, :)=Al_t(:, :, n)*Del*dDWp_(n, :)' ;

    % Интегрирование dDWp (Integration of dDWp)
    Wp(n, :)= [dDW(n, 1), Wp(n-1, 2:end)+0.5*(dDWp(n-1, 1:end)+dDWp(n, 1:end))*dt];
    % Решение навигационной задачи (Solution of the navigation problem)
if Wp(n,1)>=Tkor && PrKOR==0
    % Коррекция НЗ и уточнение инструментальных ошибок (Correction of the navigation solution and refinement of the instrument errors)
    Vp(n,:)=RV(n,5:7);
    Rp(n,:)=RV(n,2:4);
    gp(n,:)=grav311(Rp(n,:), C2);
%     Vp(n,:)=Vp(n-1,:)+(Wp(n,2:4)-Wp(n-1,2:4))+gp(n-1,:)*(Wp(n,1)-Wp(n-1,1));
%     Rp(n,:)=Rp(n-1,:)+0.5*(Vp(n,:)+Vp(n-1,:))*(Wp(n,1)-Wp(n-1,1));
%     gp(n,:)=grav311(Rp(n,:), C2);
    PrKOR=PrKOR+1;
    %PrF=PrF+1;
    Xp=Xp+X_oc(:,j-1).*DP_3S'.*p2br; % Приведение оценок к 3 СКО (Bringing the estimates to 3 sigma, i.e. de-normalization)
    DX=(Xzad+Xp)./p2br; % Разность оценки и заданной величины (Difference between the estimate and the specified value)
%     %Коррекция ИО (Correction of IE)
    dABG=Xp(1:3,:);
    Al_t(:, :, n)=Al_t(:, :, n)+[0, -dABG(1), dABG(3); dABG(1), 0, -dABG(2); -dABG(3), dABG(2), 0];
    Del=Del+[0, 0, -Xp(4); Xp(5), 0, Xp(6); 0, 0, 0];
    dOMeps=dOMeps+Xp(7:9,:);
    dOMh=dOMh+Xp(10:12,:);
    dOMnu=dOMnu+Xp(13:15,:);
    dOMro=dOMro+Xp(16:18,:);
    dOMtau=dOMtau+Xp(19:21,:);
    dro=dro+Xp(22:24,:);
    dtau=dtau+Xp(25:27,:);
else
    Vp(n,:)=Vp(n-1,:)+(Wp(n,2:4)-Wp(n-1,2:4))+gp(n-1,:)*(Wp(n,1)-Wp(n-1,1));
    Rp(n,:)=Rp(n-1,:)+0.5*(Vp(n,:)+Vp(n-1,:))*(Wp(n,1)-Wp(n-1,1));
    gp(n,:)=grav311(Rp(n,:), C2);
end
RVp(n,:)= [Wp(n,1), Rp(n,:), Vp(n,:)];
dRV(n,:)= [RV(n,1), RV(n,2:end)-RVp(n,2:end)]; % нахождение разностей ВТИ-СТИ (ВТИ=RV, СТИ=RVp) (finding the ETM-TMS differences (ETM=RV, TMS=RVp))
end
%% Фильтр Калмана (Kalman filter)
Z=dRV(:,2:end)'; % Вектор состояния (State vector)
% if Wp(n,1)>=Tkor && PrF==0
%     clear H K X_oc P
%     N=k; % Момент начала фильтрации (Filtering start instant)
%     s_fv=size(dVZ_Th_3S,2); % Размер вектора ошибок (Size of the error vector)
%
H(:, :, 1)=[dRX_Th_3S(N,:);dRY_Th_3S(N,:);dRZ_Th_3S(N,:);dVX_Th_3S(N,:);dVY_Th_3S(N,:);dVZ_Th_3S(N,:)];
%     X_oc(:,1)=zeros(s_fv,1);
%     Xp=zeros(s_fv,1);
%     P(:, :, 1)=eye(s_fv);
%     RP=eye(6).*10^(-3);
%     PrF=PrF+1;
%     j=2;
%     Tkor=Wp(end,1);
%     end
% Фильтрация (Filtering)
if Wp(n,1)<=Tkor
    N=N+16;

H(:, :, j)=[dRX_Th_3S(N, :); dRY_Th_3S(N, :); dRZ_Th_3S(N, :); dVX_Th_3S(N, :); dVY_Th_3S(N, :); dVZ_Th_3S(N, :)];

    K(:, :, j)=P(:, :, j-1)*H(:, :, j)'*(H(:, :, j)*P(:, :, j-1)*H(:, :, j)'+RP)^(-1);

    X_oc(:, j)=X_oc(:, j-1)+K(:, :, j)*(Z(:, N)-H(:, :, j)*X_oc(:, j-1));

    P(:, :, j)=P(:, :, j-1)-K(:, :, j)*H(:, :, j)*P(:, :, j-1);

    if Wp(n,1)<=Tkor && PrKOR==0
        X_oc1(:, j)=X_oc(:, j);
    else
        X_oc2(:, j)=X_oc(:, j);
    end

    j=j+1;
end
end
% % СКО ошибок оценивания (RMS of the estimation errors)
% for i=1:h
%     S_oc(:, i)=sqrt(diag(P(:, :, i)));
% end
clear h i k m n N Th g dWp_ dRX_Th_3S dRY_Th_3S dRZ_Th_3S A10 A1_t A1_tn...
d2r DP_3S_zad DP_9S2 dRV_Th dRX_Th dRY_Th dRZ_Th dt dVX_Th dVX_Th_3S...
dVY_Th dVY_Th_3S dVZ_Th dVZ_Th_3S F KOB_dRV om_x om_y om_z dW DP_3S...
gp j Pb PrKOR Rp s_fv Tkor Vp
